# dual/: sheets, chords, dual graphs, conformity (dangling chords), sheet operations.
hexdual_add_layer(dual)
if(TARGET hexdual_dual)
  target_link_libraries(hexdual_dual PUBLIC hexdual_core PRIVATE OpenMeshCore Boost::graph)
endif()
