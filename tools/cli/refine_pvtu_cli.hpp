// `hexdual refine ... -o OUT.pvtu`: the distributed one-level 2-refinement (dist/), under
// `mpirun -np N`, pieces written in parallel. In a build without MPI and p4est it is
// refused up front (require_pvtu_support) with what to do instead.
#pragma once

#include <string>

#include "cli.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/refine/refine.hpp"

namespace hexdual::cli {

/// OUT ends in .pvtu (any case).
[[nodiscard]] bool is_pvtu_path(const std::string& out);
/// Usage error (exit 2) when this hexdual has no MPI, or when --format or --plan is given
/// with a .pvtu output: before any grid is built.
void require_pvtu_support(const Args& args);
/// Refines and writes OUT.pvtu over MPI_COMM_WORLD (MPI_Init here when nobody did); rank 0
/// prints the report (--json: {"ranks","hexes","hexes_per_rank","points_per_rank",
/// "min_scaled_jacobian","invalid","closure_added","template_counts","owned_cells",
/// "ghost_cells","shipped_octants","bytes_sent","seconds","peak_rss_bytes","output","pieces"}).
/// Returns the exit status (3: written with invalid hexes under --allow-invalid).
int refine_pvtu(const Args& args, HexMesh grid, refine::RefineOptions options, const std::string& out, const std::string& what);
/// The same for a --grid or --dem grid given by its cells' corners (no rank builds the
/// grid's HexMesh: dist/refine_dist.hpp). The regions must hold no field: spec.
int refine_pvtu(const Args& args, const GridDims& dims, const refine::CellCorners& corners, refine::RefineOptions options,
                const std::string& out);

}  // namespace hexdual::cli
