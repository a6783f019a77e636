# core/: half-face hex mesh kernel, geometry, quality, grids, file formats.
hexdual_add_layer(core)
target_link_libraries(hexdual_core PRIVATE ZLIB::ZLIB)
# std::thread: the smoother visits the nodes of one colour in parallel (SmoothOptions::threads).
find_package(Threads REQUIRED)
target_link_libraries(hexdual_core PUBLIC Threads::Threads)
