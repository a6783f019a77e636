// Catch2's main for tests/dist: MPI initialised around the session, so that the same
// executable runs alone (each TEST_CASE its own CTest entry, one rank) and under
// `mpirun -np N` (the [mpi] cases with N ranks). Every rank runs every case; each
// returns its own failures, and mpirun fails when any rank does.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "hexdual/dist/refine_dist.hpp"

#ifdef HEXDUAL_TEST_SANITIZED
// OpenMPI's plugins keep allocations until exit and are unloaded before LeakSanitizer
// reports them (frames of no module, which no suppression can name): leaks are not
// checked here; ASan's other checks and UBSan are.
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif

int main(int argc, char** argv) {
  const hexdual::dist::MpiSession mpi(&argc, &argv);
  return Catch::Session().run(argc, argv);
}
