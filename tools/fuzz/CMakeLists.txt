# libFuzzer targets (tools/fuzz/README.md): one executable per tools/fuzz/fuzz_*.cpp, each
# linked with every layer library, built only with -DHEXDUAL_FUZZ=ON and clang.
# tools/fuzz/run.sh configures that build, runs the targets and reports their executions.
if(NOT HEXDUAL_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HEXDUAL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_custom_target(fuzz_targets)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE hexdual::core hexdual::dual hexdual::templates hexdual::refine hexdual_warnings)
  add_dependencies(fuzz_targets ${name})
endforeach()
# The Python conversions without Python (fuzz_py_convert.cpp says why) and the command
# line in process (fuzz_cli.cpp): their code is compiled in.
target_sources(fuzz_py_convert PRIVATE ${CMAKE_SOURCE_DIR}/tools/python/array_convert.cpp)
target_include_directories(fuzz_py_convert PRIVATE ${CMAKE_SOURCE_DIR}/tools/python)
target_link_libraries(fuzz_cli PRIVATE hexdual_cli_commands hexdual_cli_common)
