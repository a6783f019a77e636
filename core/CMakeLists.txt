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
