// refine_to_pvtu (refine_dist.hpp): plan everywhere, partition by p4est, instantiate the
// owned cells, write the pieces in parallel and the index on rank 0.
#include "hexdual/dist/refine_dist.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/memory.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dist/check.hpp"
#include "hexdual/dist/piece.hpp"
#include "hexdual/refine/region.hpp"
#include "hexdual/refine/window_plan.hpp"

#include "dist_levels.hpp"

namespace hexdual::dist {

namespace impl {

std::uint64_t peak_rss() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<std::uint64_t>(ru.ru_maxrss) * 1024;
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void agree(MPI_Comm comm, int rank, int ranks, const std::string& failure, std::uint64_t& bytes) {
  int first = failure.empty() ? ranks : rank;
  int lowest = ranks;
  MPI_Allreduce(&first, &lowest, 1, MPI_INT, MPI_MIN, comm);
  bytes += sizeof(int);
  if (lowest == ranks) return;
  std::uint64_t n = rank == lowest ? failure.size() : 0;
  MPI_Bcast(&n, 1, MPI_UINT64_T, lowest, comm);
  std::string text(n, '\0');
  if (rank == lowest) text = failure;
  MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, lowest, comm);
  if (rank == lowest) bytes += sizeof n + n;
  throw Error(text + (ranks > 1 ? " (rank " + std::to_string(lowest) + ")" : std::string()));
}

}  // namespace impl

namespace {

using impl::agree;
using impl::peak_rss;
using impl::since;

std::string problems_text(const std::vector<refine::PlanProblem>& problems) {
  std::string s;
  for (std::size_t i = 0; i < problems.size() && i < 8; ++i)
    s += "\n  " + std::string(refine::rule_name(problems[i].rule)) + ": " + problems[i].where + ": " + problems[i].detail;
  return s;
}

}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    MPI_Init(argc, argv);
    owned_ = true;
  }
}

MpiSession::~MpiSession() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (owned_ && !finalised) MPI_Finalize();
}

namespace {

/// The refusals, decided from the arguments alone, so every rank refuses alike.
void refuse_unsupported(const refine::RefineOptions& options) {
  using namespace refine;
  if (options.levels < 1) throw RefineError("refine: levels must be >= 1");
  if (options.method != Method::TwoRefinement)
    throw RefineError("refine: -o .pvtu (distributed) is 2-refinement only, not --method " + method_name(options.method));
  if (options.smooth || options.freeze_unrefined)
    throw RefineError("refine: -o .pvtu (distributed) does not smooth (--smooth, --freeze-unrefined) yet");
  if (options.regions.empty()) throw RefineError("refine: no region given");
}

/// The report's start (the rank, the peak so far), after the refusals.
DistRefineReport start_report(MPI_Comm comm, const refine::RefineOptions& options) {
  DistRefineReport rep;
  rep.peak_rss_input = peak_rss();
  MPI_Comm_rank(comm, &rep.rank);
  MPI_Comm_size(comm, &rep.ranks);
  refuse_unsupported(options);
  return rep;
}

/// The bounding box of the cells `owned` (grid_hex ids) of a grid of `dims` cells.
refine::CellBox owned_box(const GridDims& dims, std::span<const std::uint32_t> owned) {
  refine::CellBox box;
  const auto nx = static_cast<std::uint32_t>(dims[0]), nxy = nx * static_cast<std::uint32_t>(dims[1]);
  for (std::uint32_t h : owned) {
    const refine::Cell c{static_cast<std::int32_t>(h % nx), static_cast<std::int32_t>((h % nxy) / nx),
                         static_cast<std::int32_t>(h / nxy)};
    box = box.empty() ? refine::CellBox{c, c} : box.joined(refine::CellBox{c, c});
  }
  return box;
}

/// The level from closure's boxes on: every rank orders the zones and finds each cell's
/// weight from the boxes alone (window_plan.hpp), p4est partitions, and each rank plans
/// the window of its owned cells and builds, checks and writes its piece.
DistRefineReport refine_boxes(MPI_Comm comm, DistRefineReport rep, const GridDims& dims, const refine::CellCorners& corners,
                              std::span<const refine::CellBox> boxes, const refine::RefineOptions& options,
                              const std::string& out_pvtu, const WriteOptions& piece_options,
                              std::chrono::steady_clock::time_point t0) {
  using namespace refine;
  const BoxZones zones = order_box_zones(dims, boxes, corners, options.plan);
  // The whole level's masks, 2 B per cell for a moment: the weights p4est needs (one per
  // cell), the template counts, and the refusal of a mask no template fills, on every
  // rank alike (the same masks everywhere).
  std::vector<std::uint32_t> weight;
  {
    const std::vector<EdgeMask> mask = window_masks(zones, CellBox{{0, 0, 0}, {dims[0] - 1, dims[1] - 1, dims[2] - 1}});
    weight.assign(mask.size(), 1);
    const auto& table = refinement_table();
    rep.template_uses.assign(templates::default_library().size(), 0);
    std::vector<PlanProblem> problems;
    for (std::size_t h = 0; h < mask.size(); ++h) {
      if (!mask[h]) continue;
      const templates::Placement* p = table.find(mask[h]);
      if (!p) {
        if (problems.size() < 8)
          problems.push_back(PlanProblem{PlanRule::Template, std::nullopt, {}, "hex " + std::to_string(h),
                                         "split mask " + templates::to_bits(templates::SplitPattern(mask[h])) +
                                             " is filled by no library template"});
        continue;
      }
      weight[h] = static_cast<std::uint32_t>(p->hexes.size());
      ++rep.template_uses[p->index];
    }
    if (!problems.empty()) throw RefineError("refine: the plan cannot be refined:" + problems_text(problems));
  }
  rep.seconds_plan = since(t0);
  rep.peak_rss_plan = peak_rss();

  // The partition: p4est, weighted by each cell's output hexes.
  auto t = std::chrono::steady_clock::now();
  rep.partition = partition_cells(comm, dims, weight);
  std::vector<std::uint32_t>().swap(weight);
  rep.seconds_partition = since(t);
  rep.peak_rss_partition = peak_rss();

  // This rank's piece, as arrays only: no HexMesh kernel (~100 B per hex) is built, the
  // check pairs faces by their keys (check.hpp) and the writer takes the arrays.
  // Its masks: the window of its owned cells, planned from the zones (no margin: a mask
  // needs only its zone's box and order, window_plan.hpp).
  t = std::chrono::steady_clock::now();
  Piece piece;
  if (!rep.partition.owned.empty()) {
    const CellBox window = owned_box(dims, rep.partition.owned);
    piece = make_piece(dims, corners, window_masks(zones, window), window, rep.partition.owned);
    // make_piece's slot array, on huge pages, is kept for reuse when freed, but the
    // check's and the writer's arrays do not fit it: back to the system, or it sits beside
    // them at the peak.
    release_retained_memory();
  }
  return impl::finish_piece(comm, std::move(rep), std::move(piece), dims, 2, options, out_pvtu, piece_options, t0, t);
}

}  // namespace

namespace impl {

DistRefineReport finish_piece(MPI_Comm comm, DistRefineReport rep, Piece piece, const GridDims& dims, std::uint64_t key_scale,
                              const refine::RefineOptions& options, const std::string& out_pvtu, const WriteOptions& piece_options,
                              std::chrono::steady_clock::time_point t0, std::chrono::steady_clock::time_point t) {
  using namespace refine;
  const PvtuPiecePath own_path = pvtu_piece_path(out_pvtu, rep.rank);
  const bool int32_ids = lattice_keys(dims, key_scale) <= kInt32Keys;
  rep.peak_rss_piece = peak_rss();
  rep.hexes = piece.cells.size();
  rep.points = piece.points.size();
  rep.seconds_instantiate = since(t);
  rep.peak_rss_instantiate = peak_rss();
  // The pieces checked where they are (check.hpp): a face no neighbour matches stops the
  // run before anything is written, naming both ranks. Only ranks with a problem speak;
  // agree() throws the lowest one's text everywhere.
  t = std::chrono::steady_clock::now();
  std::string failure;
  rep.check = check_pieces(comm, dims, piece.cells, piece.keys, piece.source_cell, rep.partition, key_scale);
  rep.bytes_sent += rep.check.bytes_sent;
  if (rep.check.problem_count > 0)
    failure = "refine: the pieces do not conform (" + std::to_string(rep.check.all_problems) + " problems on all ranks): " +
              rep.check.problems.front();
  agree(comm, rep.rank, rep.ranks, failure, rep.bytes_sent);
  rep.seconds_check = since(t);
  t = std::chrono::steady_clock::now();
  // The cell and point data: the piece's arrays moved in (no copy, no fill of fresh pages),
  // the scaled Jacobians appended as they are computed.
  AttributeSet hex_data, node_data;
  hex_data.resize(rep.hexes);
  node_data.resize(rep.points);
  std::span<double> sj;
  try {
    (void)hex_data.adopt(keys::level.name, 1, std::move(piece.level));
    (void)hex_data.adopt(keys::template_index.name, 1, std::move(piece.template_id));
    (void)hex_data.adopt(keys::source_cell.name, 1, std::move(piece.source_cell));
    (void)hex_data.add<std::int32_t>(keys::rank.name, 1, rep.rank);
    AttributeValues<double> values;
    values.reserve(piece.cells.size());
    ScaledJacobianMemo memo;  // bitwise scaled_jacobian's values, as one process's scaled_jacobians
    for (const HexCell& cell : piece.cells) {
      HexPoints hp{};
      for (std::size_t k = 0; k < 8; ++k) hp[k] = piece.points[cell[k]];
      values.push_back(memo(hp));
    }
    sj = hex_data.adopt(keys::scaled_jacobian.name, 1, std::move(values));
    if (int32_ids) {
      auto ids = node_data.add<std::int32_t>(keys::global_node_id.name);
      for (std::size_t i = 0; i < piece.keys.size(); ++i) ids[i] = static_cast<std::int32_t>(piece.keys[i]);
    } else {
      auto ids = node_data.add<double>(keys::global_node_id.name);
      for (std::size_t i = 0; i < piece.keys.size(); ++i) ids[i] = static_cast<double>(piece.keys[i]);
    }
    detail::BigVector<std::uint64_t>().swap(piece.keys);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  agree(comm, rep.rank, rep.ranks, failure, rep.bytes_sent);
  std::uint64_t invalid = 0;
  double min_sj = 1;
  for (double v : sj) {
    invalid += hex_validity(v) != HexValidity::Valid;
    min_sj = std::min(min_sj, v);
  }
  MPI_Allreduce(&invalid, &rep.invalid, 1, MPI_UINT64_T, MPI_SUM, comm);
  MPI_Allreduce(&min_sj, &rep.min_scaled_jacobian, 1, MPI_DOUBLE, MPI_MIN, comm);
  rep.hexes_per_rank.assign(static_cast<std::size_t>(rep.ranks), 0);
  MPI_Allgather(&rep.hexes, 1, MPI_UINT64_T, rep.hexes_per_rank.data(), 1, MPI_UINT64_T, comm);
  rep.bytes_sent += sizeof invalid + sizeof min_sj + sizeof rep.hexes;
  for (std::uint64_t n : rep.hexes_per_rank) rep.total_hexes += n;
  rep.seconds_instantiate += since(t);
  if (rep.invalid > 0 && !options.allow_invalid)
    throw RefineError("the result has " + std::to_string(rep.invalid) + " invalid hexes (lowest scaled Jacobian " +
                      short_number(rep.min_scaled_jacobian) + "); nothing written (--allow-invalid writes it anyway)");

  // The pieces in parallel, then the index: all or nothing.
  t = std::chrono::steady_clock::now();
  for (int r = 0; r < rep.ranks; ++r)
    if (rep.hexes_per_rank[static_cast<std::size_t>(r)] > 0) rep.pieces.push_back(pvtu_piece_path(out_pvtu, r).source);
  bool wrote = false;
  try {
    if (rep.hexes > 0) {
      write_vtu_arrays({piece.points, piece.cells, node_data, hex_data}, own_path.file, piece_options);
      wrote = true;
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  auto remove_own = [&] {
    if (wrote) std::filesystem::remove(own_path.file);
  };
  try {
    agree(comm, rep.rank, rep.ranks, failure, rep.bytes_sent);
  } catch (...) {
    remove_own();
    throw;
  }
  try {
    if (rep.rank == 0) {
      const PvtuArray point_data[] = {{keys::global_node_id.name, int32_ids, 1}};
      const PvtuArray cell_data[] = {{keys::level.name, true, 1}, {keys::template_index.name, true, 1},
                                     {keys::source_cell.name, true, 1}, {keys::rank.name, true, 1},
                                     {keys::scaled_jacobian.name, false, 1}};
      write_pvtu(out_pvtu, rep.pieces, point_data, cell_data);
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  try {
    agree(comm, rep.rank, rep.ranks, failure, rep.bytes_sent);
  } catch (...) {
    remove_own();
    throw;
  }
  rep.seconds_write = since(t);
  rep.seconds_total = since(t0);
  rep.peak_rss_bytes = peak_rss();
  return rep;
}

}  // namespace impl

DistRefineReport refine_to_pvtu(MPI_Comm comm, HexMesh grid, const refine::RefineOptions& options, const std::string& out_pvtu,
                                const WriteOptions& piece_options, const std::string& what) {
  using namespace refine;
  const auto t0 = std::chrono::steady_clock::now();
  DistRefineReport rep = start_report(comm, options);
  require_finite_points(grid, what);
  // Marks and closure on the grid (every region kind, field: too), then the level from
  // the boxes with the grid's cells' corners, as for a grid given by its points.
  LatticeMesh lm = start_refinement(std::move(grid), what);
  if (options.levels > 1) {
    // Several levels: the grid as its lattice view lists it (hex h is cell lm.cell[h]).
    std::vector<std::uint32_t> cell_of(lm.mesh.n_hexes());
    for (std::uint32_t h = 0; h < cell_of.size(); ++h) {
      const Cell& c = lm.cell[h];
      cell_of[h] = grid_hex(lm.base_dims, c[0], c[1], c[2]);
    }
    const GridDims dims = lm.base_dims;
    return impl::refine_levels(comm, std::move(rep), std::move(lm.mesh), dims, cell_of, options, out_pvtu, piece_options, what, t0);
  }
  const std::vector<CellBox> boxes =
      close_to_boxes(lm, mark_region(lm, options.regions), options.closure, options.concave, rep.closure);
  const CellCorners corners = [&lm](const Cell& c) { return lm.mesh.hex_points(lm.hex_at(c)); };
  return refine_boxes(comm, std::move(rep), lm.base_dims, corners, boxes, options, out_pvtu, piece_options, t0);
}

DistRefineReport refine_to_pvtu(MPI_Comm comm, const GridDims& dims, const refine::CellCorners& corners,
                                const refine::RefineOptions& options, const std::string& out_pvtu, const WriteOptions& piece_options) {
  using namespace refine;
  const auto t0 = std::chrono::steady_clock::now();
  DistRefineReport rep = start_report(comm, options);
  if (options.levels > 1) {
    impl::refuse_key_overflow(dims, options.levels);
    // Several levels: the grid built from its cells' corners (hex h = grid_hex h, corners
    // in VTK order along the axes; each point from a cell that has it: the same bits).
    const auto nx = std::size_t(dims[0]), ny = std::size_t(dims[1]), nz = std::size_t(dims[2]);
    std::vector<Vec3> points((nx + 1) * (ny + 1) * (nz + 1));
    std::vector<HexCell> cells(nx * ny * nz);
    std::vector<std::uint32_t> cell_of(cells.size());
    auto point_id = [&](std::size_t i, std::size_t j, std::size_t k) { return static_cast<std::uint32_t>(i + (nx + 1) * (j + (ny + 1) * k)); };
    for (std::size_t k = 0; k < nz; ++k)
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
          const std::uint32_t h = grid_hex(dims, int(i), int(j), int(k));
          const HexPoints hp = corners(Cell{int(i), int(j), int(k)});
          for (std::size_t c = 0; c < 8; ++c) {
            const auto& d = hex::kCornerCoords[c];
            const std::uint32_t v = point_id(i + std::size_t(d[0]), j + std::size_t(d[1]), k + std::size_t(d[2]));
            cells[h][c] = v;
            points[v] = hp[c];
          }
          cell_of[h] = h;
        }
    return impl::refine_levels(comm, std::move(rep), HexMesh(std::move(points), std::move(cells)), dims, cell_of, options, out_pvtu,
                               piece_options, "the grid", t0);
  }
  const std::vector<CellBox> boxes = grid_closure(dims, options.regions, corners, options.closure, options.concave, rep.closure);
  return refine_boxes(comm, std::move(rep), dims, corners, boxes, options, out_pvtu, piece_options, t0);
}

}  // namespace hexdual::dist
