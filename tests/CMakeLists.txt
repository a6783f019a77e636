# One Catch2 executable per layer; each test case is registered with CTest.
find_package(Catch2 REQUIRED)
include(Catch)

add_library(hexdual_catch_main STATIC catch_main.cpp)
target_link_libraries(hexdual_catch_main PUBLIC Catch2::Catch2)

# Test fixtures and shared data are reached through these paths.
set(HEXDUAL_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

function(hexdual_add_tests layer)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  add_executable(test_${layer} ${srcs})
  target_link_libraries(test_${layer} PRIVATE hexdual_catch_main ${ARGN} hexdual_warnings)
  target_compile_definitions(test_${layer} PRIVATE HEXDUAL_TEST_DATA="${HEXDUAL_TEST_DATA}"
                             HEXDUAL_TEMPLATE_DATA="${CMAKE_SOURCE_DIR}/templates/data"
                             HEXDUAL_EXAMPLES="${CMAKE_SOURCE_DIR}/tools/examples"
                             HEXDUAL_CLI="$<TARGET_FILE:hexdual>")
  if(HEXDUAL_SANITIZE)
    target_compile_definitions(test_${layer} PRIVATE HEXDUAL_TEST_SANITIZED)
  endif()
  add_dependencies(test_${layer} hexdual)
  # --warn NoTests: a CTest entry whose filter matches no test case fails instead of
  # passing empty (a ';' in a TEST_CASE name splits the CMake list and did that).
  catch_discover_tests(test_${layer} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} EXTRA_ARGS --warn NoTests)
endfunction()

hexdual_add_tests(core hexdual::core)
# test_io_exodus.cpp writes its fixtures with the Exodus library itself (core/CMakeLists.txt finds it).
target_link_libraries(test_core PRIVATE ${EXODUSII_LIBRARY})
hexdual_add_tests(dual hexdual::dual hexdual::core)
hexdual_add_tests(templates hexdual::templates hexdual::dual hexdual::core)
hexdual_add_tests(refine hexdual::refine hexdual::templates hexdual::dual hexdual::core)
hexdual_add_tests(tools hexdual::core)

# HEXDUAL_RETAIN_MIB is read once per process: the case that checks it runs again in
# processes of its own with a valid and a malformed value.
add_test(NAME core_memory_retain_env_fixed COMMAND test_core [retain_env])
add_test(NAME core_memory_retain_env_malformed COMMAND test_core [retain_env])
set_tests_properties(core_memory_retain_env_fixed PROPERTIES ENVIRONMENT HEXDUAL_RETAIN_MIB=24)
set_tests_properties(core_memory_retain_env_malformed PROPERTIES ENVIRONMENT HEXDUAL_RETAIN_MIB=12x)

# The stand-alone guard of tools/test.sh: it passes on this tree and fails on a tree
# with one tracked file that refers to the folder beside the checkout.
add_test(NAME standalone_guard_passes_on_the_repository COMMAND bash ${CMAKE_SOURCE_DIR}/tools/check_standalone.sh ${CMAKE_SOURCE_DIR})
add_test(NAME standalone_guard_catches_an_outside_reference
         COMMAND bash -c "set -e; d=$(mktemp -d); trap 'rm -rf $d' EXIT; git -C $d init -q; printf 'see ../%s/data/x.txt\\n' shared > $d/notes.md; git -C $d add notes.md; ! bash ${CMAKE_SOURCE_DIR}/tools/check_standalone.sh $d")

# The Python module's tests (tests/python, pytest), with the module from the build tree and
# the CLI to compare with; tools/test.sh installs the packages they need.
get_property(_python GLOBAL PROPERTY HEXDUAL_PYTHON_EXECUTABLE)
if(TARGET hexdual_python AND _python)
  add_test(NAME python_pytest
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python HEXDUAL_CLI=$<TARGET_FILE:hexdual>
                   "${_python}" -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()

# dist/ (a build with MPI and p4est): every TEST_CASE a CTest entry in one process (one
# rank, MPI started by the executable), and the [mpi] cases again under mpirun with 2, 3
# and 4 ranks (oversubscribed: CI has 2 cores; as root OpenMPI needs its two variables).
if(HEXDUAL_HAVE_MPI)
  file(GLOB dist_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dist/*.cpp)
  add_executable(test_dist ${dist_test_srcs})
  target_link_libraries(test_dist PRIVATE Catch2::Catch2 hexdual::dist hexdual::refine ${P4EST_LIBRARY} ${SC_LIBRARY} hexdual_warnings)
  target_include_directories(test_dist SYSTEM PRIVATE ${P4EST_INCLUDE_DIR})
  set(_mpi_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1)
  if(HEXDUAL_SANITIZE)
    target_compile_definitions(test_dist PRIVATE HEXDUAL_TEST_SANITIZED)
    # OpenMPI's plugins keep allocations until exit and are unloaded before LeakSanitizer
    # reports them (frames of no module: no suppression can name them); ASan's other
    # checks and UBSan stay on.
    list(APPEND _mpi_env ASAN_OPTIONS=detect_leaks=0)
  endif()
  # (Discovered entries get no list-valued ENVIRONMENT through catch_discover_tests: the
  # executables set what they need themselves, mpi_main.cpp and test_dist_cli.cpp. The one
  # value they cannot set is ASAN_OPTIONS: the environment's (tools/test.sh asks for leak
  # checks) wins over __asan_default_options, so the sanitized entries get it here.)
  if(HEXDUAL_SANITIZE)
    catch_discover_tests(test_dist EXTRA_ARGS --warn NoTests PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  else()
    catch_discover_tests(test_dist EXTRA_ARGS --warn NoTests)
  endif()
  # The CLI's -o OUT.pvtu from a plain test process (the CLI starts MPI itself).
  add_executable(test_dist_cli ${CMAKE_CURRENT_SOURCE_DIR}/dist_cli/test_dist_cli.cpp)
  target_link_libraries(test_dist_cli PRIVATE hexdual_catch_main hexdual::core hexdual_warnings)
  target_compile_definitions(test_dist_cli PRIVATE HEXDUAL_CLI="$<TARGET_FILE:hexdual>" HEXDUAL_EXAMPLES="${CMAKE_SOURCE_DIR}/tools/examples")
  add_dependencies(test_dist_cli hexdual)
  if(HEXDUAL_SANITIZE)
    target_compile_definitions(test_dist_cli PRIVATE HEXDUAL_TEST_SANITIZED)
  endif()
  catch_discover_tests(test_dist_cli EXTRA_ARGS --warn NoTests)
  foreach(np 2 3 4)
    add_test(NAME dist_mpi_np${np} COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
             $<TARGET_FILE:test_dist> [mpi])
    set_tests_properties(dist_mpi_np${np} PROPERTIES ENVIRONMENT "${_mpi_env}" PROCESSORS 2)
  endforeach()
endif()
