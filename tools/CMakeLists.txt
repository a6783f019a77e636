# tools/: the hexdual command-line tool, the Python module, the fuzz targets and the
# benchmarks.

# The CLI's framework (arguments, JSON writer) and the JSON forms of the reports, shared by
# the CLI and the Python module so that both give the same keys.
add_library(hexdual_cli_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/reports.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/cli/validity_cli.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/cell_set_arg.cpp)
target_include_directories(hexdual_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(hexdual_cli_common PUBLIC hexdual::core hexdual::dual hexdual::templates hexdual::refine
                      PRIVATE hexdual_warnings)

# The commands and their dispatch, as objects (each command registers itself at static
# initialisation, which a static library's unreferenced members would skip): the
# executable and the fuzz target over argument vectors (tools/fuzz/fuzz_cli.cpp) link them.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/cmd_*.cpp)
add_library(hexdual_cli_commands OBJECT ${cli_srcs} ${CMAKE_CURRENT_SOURCE_DIR}/cli/dispatch.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/cli/refine_pvtu_cli.cpp)
target_link_libraries(hexdual_cli_commands PUBLIC hexdual_cli_common PRIVATE hexdual_warnings)
if(HEXDUAL_HAVE_MPI)  # refine -o OUT.pvtu (dist/)
  target_link_libraries(hexdual_cli_commands PUBLIC hexdual::dist)
endif()
add_executable(hexdual ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
target_link_libraries(hexdual PRIVATE hexdual_cli_commands hexdual_cli_common hexdual_warnings)
install(TARGETS hexdual RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_subdirectory(python)
add_subdirectory(fuzz)

if(HEXDUAL_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
    foreach(src ${bench_srcs})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE hexdual::core hexdual::dual hexdual::templates hexdual::refine
                            benchmark::benchmark hexdual_warnings)
      # bench_smooth's curved case reads tests/data/published/rockerarm.mesh (smooth_cases.hpp).
      target_compile_definitions(${name} PRIVATE HEXDUAL_PUBLISHED="${CMAKE_SOURCE_DIR}/tests/data/published")
    endforeach()
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()

# tools/dev/refine_dump: refine_grid's results on the refine/ property tests' random cases,
# as text, to compare two builds byte for byte (tools/dev/README.md). Built with the
# benchmarks, run by hand; the cases come from tests/refine/random_cases.hpp.
if(HEXDUAL_BUILD_BENCH)
  add_executable(refine_dump ${CMAKE_CURRENT_SOURCE_DIR}/dev/refine_dump.cpp)
  target_include_directories(refine_dump PRIVATE ${CMAKE_SOURCE_DIR}/tests/refine)
  target_compile_definitions(refine_dump PRIVATE HEXDUAL_EXAMPLES="${CMAKE_SOURCE_DIR}/tools/examples")
  target_link_libraries(refine_dump PRIVATE hexdual::core hexdual::dual hexdual::templates hexdual::refine hexdual_warnings)
endif()
