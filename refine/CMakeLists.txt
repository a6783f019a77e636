# refine/: marking, closure, transition planning as sheet insertions, instantiation of the
# 2-refinement templates, repeated levels. On top of templates/ (placement table), dual/
# (conformity checker, Boost.Graph) and core/.
hexdual_add_layer(refine)
# std::async: refine_grid runs its quality passes on a second thread (RefineOptions::threads).
find_package(Threads REQUIRED)
target_link_libraries(hexdual_refine PUBLIC hexdual_templates hexdual_dual hexdual_core Threads::Threads)
