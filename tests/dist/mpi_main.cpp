// Catch2's main for tests/dist: MPI initialised around the session, so that the same
// executable runs alone (each TEST_CASE its own CTest entry, one rank) and under
// `mpirun -np N` (the [mpi] cases with N ranks). Every rank runs every case; each
// returns its own failures, and mpirun fails when any rank does.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "hexdual/dist/refine_dist.hpp"

int main(int argc, char** argv) {
  const hexdual::dist::MpiSession mpi(&argc, &argv);
  return Catch::Session().run(argc, argv);
}
