# dual/: sheets, chords, dual graphs, conformity (dangling chords), sheet operations.
# The library is a glob over dual/src (hexdual_add_layer).
hexdual_add_layer(dual)
# surfaces.hpp and graphs.hpp expose OpenMesh and Boost.Graph types, so both are public.
# Their headers are included as SYSTEM so that -Werror applies to our code only.
target_link_libraries(hexdual_dual PUBLIC hexdual_core OpenMeshCore Boost::graph)
get_target_property(_om_inc OpenMeshCore INTERFACE_INCLUDE_DIRECTORIES)
if(_om_inc)
  target_include_directories(hexdual_dual SYSTEM PUBLIC ${_om_inc})
endif()
target_include_directories(hexdual_dual SYSTEM PUBLIC ${Boost_INCLUDE_DIRS})
