# core/: half-face hex mesh kernel, geometry, quality, grids, file formats.
hexdual_add_layer(core)
target_link_libraries(hexdual_core PRIVATE ZLIB::ZLIB)
# std::thread: the smoother visits the nodes of one colour in parallel (SmoothOptions::threads).
find_package(Threads REQUIRED)
target_link_libraries(hexdual_core PUBLIC Threads::Threads)
# The smoother's term loops vectorise only if sqrt need not set errno (its argument, a
# product of squared lengths, is never negative; results are the same bits either way).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/smooth.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
endif()
# Exodus II (the format of Cubit, Sculpt and Sandia's automesh) through the reference
# library, Debian's libexodusii-dev (SEACAS exodus, over NetCDF), not a hand-written NetCDF
# parser. Only io_exodus.cpp includes it; the library brings its own NetCDF, so NetCDF
# itself is not linked here (two NetCDF builds in one process would clash).
find_path(EXODUSII_INCLUDE_DIR exodusII.h)
find_library(EXODUSII_LIBRARY NAMES exoIIv2c exodus)
if(NOT EXODUSII_INCLUDE_DIR OR NOT EXODUSII_LIBRARY)
  message(FATAL_ERROR "Exodus II library not found: install libexodusii-dev (tools/setup.sh does)")
endif()
if(NOT EXODUSII_INCLUDE_DIR IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)  # not /usr/include: that breaks #include_next
  set_source_files_properties(src/io_exodus.cpp PROPERTIES INCLUDE_DIRECTORIES "${EXODUSII_INCLUDE_DIR}")
endif()
target_link_libraries(hexdual_core PRIVATE ${EXODUSII_LIBRARY})
