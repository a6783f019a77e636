# dist/: distributed 2-refinement over MPI and p4est (a forest of octrees whose trees are
# the input grid's cells, partitioned by the output hexes each cell makes), pieces written
# in parallel as ParaView's parallel VTU. On top of refine/ (the plan, the templates).
hexdual_add_layer(dist)
target_link_libraries(hexdual_dist PUBLIC hexdual_refine hexdual_core MPI::MPI_CXX
                      PRIVATE ${P4EST_LIBRARY} ${SC_LIBRARY})
# p4est's and libsc's headers are not written for -Wconversion -Wold-style-cast: SYSTEM.
target_include_directories(hexdual_dist SYSTEM PRIVATE ${P4EST_INCLUDE_DIR})
# HEXDUAL_HAVE_MPI for the CLI; MPI's deprecated C++ bindings left out (only the C API is used).
target_compile_definitions(hexdual_dist PUBLIC HEXDUAL_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
