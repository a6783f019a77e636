cmake_minimum_required(VERSION 3.20)
project(hexdual VERSION 0.1.0 LANGUAGES CXX)

# hexdual: dual topology of all-hex meshes and conforming adaptive 2-refinement.
# Layers (arrows point down): tools -> dist -> refine -> templates -> dual -> core
# (dist/: distributed refinement over MPI and p4est, built when they are found).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HEXDUAL_WERROR "Treat warnings as errors" OFF)
option(HEXDUAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEXDUAL_BUILD_TESTS "Build the Catch2 tests" ON)
option(HEXDUAL_BUILD_BENCH "Build the Google Benchmark benchmarks" ON)
set(HEXDUAL_MPI AUTO CACHE STRING "Distributed refinement (dist/) over MPI and p4est: AUTO (when both are found), ON or OFF")
set_property(CACHE HEXDUAL_MPI PROPERTY STRINGS AUTO ON OFF)
option(HEXDUAL_FUZZ "Build the libFuzzer targets of tools/fuzz (clang): every library is instrumented" OFF)

include(GNUInstallDirs)

# Warnings and sanitizers go to an interface target that every hexdual target links
# privately, so they do not leak into consumers through the installed package.
add_library(hexdual_warnings INTERFACE)
target_compile_options(hexdual_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast)
if(HEXDUAL_WERROR)
  target_compile_options(hexdual_warnings INTERFACE -Werror)
endif()
if(HEXDUAL_SANITIZE)
  target_compile_options(hexdual_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(hexdual_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(HEXDUAL_FUZZ)
  # Coverage for libFuzzer and ASan + UBSan in every library the targets link (tools/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(ZLIB REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS graph)

# hexdual_add_layer(NAME): a library from NAME/src/*.cpp with public headers
# in NAME/include, exported as hexdual::NAME; the layer's CMakeLists.txt links what it uses.
function(hexdual_add_layer name)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(hexdual_${name} ${srcs})
  add_library(hexdual::${name} ALIAS hexdual_${name})
  set_target_properties(hexdual_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(hexdual_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(hexdual_${name} PRIVATE $<BUILD_INTERFACE:hexdual_warnings>)
  install(TARGETS hexdual_${name} EXPORT hexdualTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

add_subdirectory(core)
add_subdirectory(dual)
add_subdirectory(templates)
add_subdirectory(refine)

# dist/: MPI (Debian's OpenMPI) and p4est/libsc (Debian's libp4est-dev). Without them the
# serial build is unchanged and `hexdual refine -o OUT.pvtu` says the build has no MPI.
set(HEXDUAL_HAVE_MPI OFF)
if(NOT HEXDUAL_MPI STREQUAL "OFF")
  # MPI's C API (all dist/ calls) comes with the CXX component (MPI::MPI_CXX links libmpi);
  # the C component would need the C language enabled here and in every consumer.
  find_package(MPI COMPONENTS CXX)
  find_path(P4EST_INCLUDE_DIR p8est.h)
  find_library(P4EST_LIBRARY p4est)
  find_library(SC_LIBRARY sc)
  if(MPI_FOUND AND P4EST_INCLUDE_DIR AND P4EST_LIBRARY AND SC_LIBRARY)
    set(HEXDUAL_HAVE_MPI ON)
  elseif(HEXDUAL_MPI STREQUAL "ON")
    message(FATAL_ERROR "HEXDUAL_MPI=ON: MPI or p4est not found (install libopenmpi-dev openmpi-bin libp4est-dev; tools/setup.sh does)")
  else()
    message(STATUS "MPI or p4est not found: dist/ (distributed refinement, .pvtu output) is not built")
  endif()
endif()
if(HEXDUAL_HAVE_MPI)
  add_subdirectory(dist)
endif()
add_subdirectory(tools)

if(HEXDUAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The installed package: find_package(hexdual) gives hexdual::core (and the other layers).
include(CMakePackageConfigHelpers)
install(EXPORT hexdualTargets NAMESPACE hexdual:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexdual)
configure_package_config_file(cmake/hexdualConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/hexdualConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexdual)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hexdualConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hexdualConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/hexdualConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hexdual)
