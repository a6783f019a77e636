# libFuzzer targets: configured only with -DHEXDUAL_FUZZ=ON and clang (see tools/fuzz/README.md).
option(HEXDUAL_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(NOT HEXDUAL_FUZZ)
  return()
endif()
