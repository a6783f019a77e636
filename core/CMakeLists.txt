# core/: half-face hex mesh kernel, geometry, quality, grids, file formats.
hexdual_add_layer(core)
target_link_libraries(hexdual_core PRIVATE ZLIB::ZLIB)
