// dist/: the half-lattice keys, p4est's brick as the grid's cells, the pieces against the
// one-process instantiation, the .pvtu reader, and (tag [mpi], also under mpirun -np 2..4)
// the partition and the distributed refinement against refine_grid.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <fstream>
#include <set>

#include "dist_fixtures.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/dist/check.hpp"
#include "hexdual/dist/partition.hpp"
#include "hexdual/dist/refine_dist.hpp"
#include "hexdual/dual/conformity.hpp"

using namespace hexdual;
namespace fs = std::filesystem;

namespace {

int mpi_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int mpi_size() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

/// A fresh folder every rank knows (made by rank 0, its name broadcast).
fs::path shared_dir(const std::string& tag) {
  std::string path;
  if (mpi_rank() == 0) {
    path = (fs::temp_directory_path() / ("hexdual_dist_" + tag + "_" + std::to_string(getpid()))).string();
    fs::remove_all(path);
    fs::create_directories(path);
  }
  int n = static_cast<int>(path.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
  path.resize(static_cast<std::size_t>(n));
  MPI_Bcast(path.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
  return path;
}

/// A one-hex piece: the unit cube at x0 along x, its corners' ids x + 3 (y + 2 z) over the
/// 3x2x2 points of two cubes side by side (or no id array when `ids` is false).
HexMesh cube_piece(int x0, bool ids, double shift = 0) {
  std::vector<Vec3> pts;
  std::vector<std::int32_t> id;
  for (int k = 0; k < 8; ++k) {
    const auto& c = hex::kCornerCoords[static_cast<std::size_t>(k)];
    pts.push_back({double(x0 + c[0]) + (k == 0 ? shift : 0), double(c[1]), double(c[2])});
    id.push_back((x0 + c[0]) + 3 * (c[1] + 2 * c[2]));
  }
  HexMesh m(pts, std::vector<HexCell>{{0, 1, 2, 3, 4, 5, 6, 7}});
  if (ids) std::ranges::copy(id, m.vertex_attributes().add(keys::global_node_id).begin());
  (void)m.hex_attributes().add(keys::level, x0);
  return m;
}

/// Case `trial`'s grid: the unit grid, or (odd trials) the same perturbed.
HexMesh grid_of(const dfx::Case& c, int trial) {
  return trial % 2 ? dfx::perturbed_grid(c.dims, unsigned(1000 + trial)) : dfx::unit_grid(c.dims);
}

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

std::string index_of(std::initializer_list<std::string> pieces) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\">\n<PUnstructuredGrid>\n";
  for (const auto& p : pieces) s += "<Piece Source=\"" + p + "\"/>\n";
  return s + "</PUnstructuredGrid>\n</VTKFile>\n";
}

}  // namespace

TEST_CASE("half_lattice_key numbers the half lattice x fastest", "[dist]") {
  // A 2x3x4 grid has a 5x7x9 half lattice: (x, y, z) is x + 5 (y + 7 z).
  const GridDims d{2, 3, 4};
  CHECK(dist::half_lattice_key(d, 0, 0, 0) == 0);
  CHECK(dist::half_lattice_key(d, 4, 0, 0) == 4);
  CHECK(dist::half_lattice_key(d, 0, 1, 0) == 5);
  CHECK(dist::half_lattice_key(d, 1, 2, 3) == 1 + 5 * (2 + 7 * 3));
  CHECK(dist::half_lattice_key(d, 4, 6, 8) == 5 * 7 * 9 - 1);
  CHECK(dist::half_lattice_keys(d) == 315);
}

TEST_CASE("the forest's trees are cubes of 2^L cells, at most kMaxTrees of them", "[dist]") {
  // 128^3: trees of 8^3 cells make 16^3 = 4096 > 1024 trees, of 16^3 cells 8^3 = 512.
  CHECK(dist::forest_layout({128, 128, 128}).level == 4);
  CHECK(dist::forest_layout({128, 128, 128}).trees == GridDims{8, 8, 8});
  CHECK(dist::forest_layout({1, 1, 1}).level == 0);
  CHECK(dist::forest_layout({3, 2, 5}).trees == GridDims{3, 2, 5});  // 30 trees of one cell
  // 2000 cells in a row: 1000 trees of 2 cells (2000 > 1024 at level 0).
  CHECK(dist::forest_layout({2000, 1, 1}).level == 1);
  CHECK(dist::forest_layout({2000, 1, 1}).trees == GridDims{1000, 1, 1});
  // 100 x 100 x 3 (a DEM's shape): level 2 gives 25 x 25 x 1 = 625 trees, level 1 2500.
  CHECK(dist::forest_layout({100, 100, 3}).level == 2);
  CHECK_THROWS_WITH(dist::forest_layout({4, 0, 4}), Catch::Contains("4x0x4"));
}

TEST_CASE("the forest's curve visits every cell once, tree by tree, in Morton order inside a tree", "[dist]") {
  for (const GridDims d : {GridDims{1, 1, 1}, GridDims{3, 2, 5}, GridDims{5, 7, 3}, GridDims{40, 3, 2}, GridDims{2000, 1, 1},
                           GridDims{33, 33, 2}}) {
    INFO(d[0] << "x" << d[1] << "x" << d[2]);
    const int level = dist::forest_layout(d).level;
    const std::vector<refine::Cell> cells = dist::curve_cells(d);
    REQUIRE(cells.size() == std::size_t(d[0] * d[1] * d[2]));
    std::set<std::uint32_t> seen;
    for (const auto& c : cells) seen.insert(grid_hex(d, c[0], c[1], c[2]));
    CHECK(seen.size() == cells.size());  // a bijection onto the cells
    // The Morton key of a cell in its tree: the bits of its offset interleaved, x lowest.
    auto morton = [&](const refine::Cell& c) {
      std::uint64_t key = 0;
      for (int b = 0; b < level; ++b)
        for (std::size_t a = 0; a < 3; ++a) key |= std::uint64_t((c[a] >> b) & 1) << (3 * b + int(a));
      return key;
    };
    auto tree = [&](const refine::Cell& c) { return std::array<int, 3>{c[0] >> level, c[1] >> level, c[2] >> level}; };
    std::set<std::array<int, 3>> trees_done;
    for (std::size_t i = 1; i < cells.size(); ++i) {
      if (tree(cells[i]) == tree(cells[i - 1])) {
        CHECK(morton(cells[i]) > morton(cells[i - 1]));
      } else {
        CHECK(trees_done.insert(tree(cells[i - 1])).second);  // each tree's cells in one run
      }
    }
    CHECK_FALSE(trees_done.contains(tree(cells.back())));
  }
}

TEST_CASE("the pieces of any partition together are the one-process instantiation", "[dist]") {
  std::mt19937 rng(2501);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const dfx::Case c = dfx::random_case(rng);
    INFO(c.text);
    const refine::PlanOnly p = refine::plan_grid(dfx::unit_grid(c.dims), c.options);
    if (!p.problems.empty() || !p.plan.blocks.empty()) continue;
    // Every other case on a perturbed grid (its points compared bit for bit), keyed by
    // the unit grid's refinement, whose points are numbered alike (the same plan).
    const bool perturbed = trial % 2 == 1;
    const refine::LatticeMesh lm = refine::start_refinement(perturbed ? dfx::perturbed_grid(c.dims, unsigned(trial)) : dfx::unit_grid(c.dims));
    const HexMesh one = refine::instantiate_plan(lm, p.plan, 1).mesh;
    const HexMesh twin = refine::instantiate_plan(refine::start_refinement(dfx::unit_grid(c.dims)), p.plan, 1).mesh;
    const std::vector<std::int64_t> keys = dfx::position_keys(c.dims, twin);
    // Hexes dealt to 1..4 parts at random (no curve: any split must glue).
    const int parts = std::uniform_int_distribution<int>(1, 4)(rng);
    std::vector<std::vector<std::uint32_t>> owned(static_cast<std::size_t>(parts));
    for (std::uint32_t h = 0; h < lm.mesh.n_hexes(); ++h)
      owned[std::uniform_int_distribution<std::size_t>(0, owned.size() - 1)(rng)].push_back(h);
    dfx::Records got;
    for (const auto& o : owned) {
      const dist::Piece piece = dist::make_piece(lm, p.plan, o);
      for (std::size_t v = 0; v < piece.points.size(); ++v) {
        const auto k = static_cast<std::int64_t>(piece.keys[v]);
        if (!perturbed) CHECK(k == dfx::key_of_position(c.dims, piece.points[v]));  // the key is where the node is
        got.points.emplace_back(k, piece.points[v].x, piece.points[v].y, piece.points[v].z);
      }
      for (std::size_t h = 0; h < piece.cells.size(); ++h) {
        std::array<std::int64_t, 8> k{};
        for (std::size_t i = 0; i < 8; ++i) k[i] = static_cast<std::int64_t>(piece.keys[piece.cells[h][i]]);
        got.hexes.emplace_back(k, piece.level[h], piece.template_id[h], piece.source_cell[h]);
      }
    }
    std::sort(got.hexes.begin(), got.hexes.end());
    std::sort(got.points.begin(), got.points.end());
    got.points.erase(std::unique(got.points.begin(), got.points.end()), got.points.end());
    const dfx::Records want = dfx::records(one, keys);
    REQUIRE(std::count(keys.begin(), keys.end(), -1) == 0);
    CHECK(got.hexes == want.hexes);
    CHECK(got.points == want.points);  // one position per key: the pieces agree bit for bit
    ++compared;
  }
  CHECK(compared >= 30);
}

TEST_CASE("make_piece refuses another mesh's plan and concave zones", "[dist]") {
  const GridDims d{6, 6, 2};
  refine::RefineOptions o;
  o.regions = {refine::parse_region("box:0-3,0-1,0-1"), refine::parse_region("box:0-1,0-3,0-1")};  // an L prism
  const refine::PlanOnly p = refine::plan_grid(dfx::unit_grid(d), o);
  const refine::LatticeMesh lm = refine::start_refinement(dfx::unit_grid(d));
  REQUIRE(p.problems.empty());
  REQUIRE_FALSE(p.plan.blocks.empty());
  const std::vector<std::uint32_t> all{0, 1, 2};
  CHECK_THROWS_WITH(dist::make_piece(lm, p.plan, all), Catch::Contains("concave zones"));
  const refine::LatticeMesh other = refine::start_refinement(dfx::unit_grid({2, 2, 2}));
  CHECK_THROWS_WITH(dist::make_piece(other, p.plan, all), Catch::Contains("another mesh"));
}

TEST_CASE("a .pvtu is its pieces glued by global_node_id, refused without it", "[dist]") {
  const fs::path dir = fs::temp_directory_path() / ("hexdual_pvtu_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_mesh(cube_piece(0, true), (dir / "a_0.vtu").string());
  write_mesh(cube_piece(1, true), (dir / "a_1.vtu").string());
  const PvtuArray pd[] = {{"global_node_id", true, 1}};
  const PvtuArray cd[] = {{"level", true, 1}};
  const std::string pieces[] = {"a_0.vtu", "a_1.vtu"};
  write_pvtu((dir / "a.pvtu").string(), pieces, pd, cd);
  const HexMesh m = read_mesh((dir / "a.pvtu").string());
  // Two cubes sharing a face: 12 points, not 16; one interior face, conforming.
  CHECK(m.n_hexes() == 2);
  CHECK(m.n_vertices() == 12);
  CHECK(m.n_boundary_faces() == 10);
  CHECK(check_conformity(m).conforming);
  CHECK(m.hex_attributes().get<std::int32_t>("level")[1] == 1);

  // Without the ids: refused, naming the index's line and the piece.
  write_mesh(cube_piece(1, false), (dir / "b_1.vtu").string());
  write_text(dir / "b.pvtu", index_of({"a_0.vtu", "b_1.vtu"}));
  CHECK_THROWS_WITH(read_mesh((dir / "b.pvtu").string()),
                    Catch::Contains("b.pvtu:5") && Catch::Contains("'b_1.vtu'") && Catch::Contains("never by coordinates"));
  // One id at two places: both pieces named.
  write_mesh(cube_piece(1, true, 0.25), (dir / "c_1.vtu").string());
  write_text(dir / "c.pvtu", index_of({"a_0.vtu", "c_1.vtu"}));
  CHECK_THROWS_WITH(read_mesh((dir / "c.pvtu").string()), Catch::Contains("'c_1.vtu'") && Catch::Contains("'a_0.vtu'"));
  // A missing piece, an index of no piece, a VTU that is no index.
  write_text(dir / "d.pvtu", index_of({"a_0.vtu", "gone.vtu"}));
  CHECK_THROWS_WITH(read_mesh((dir / "d.pvtu").string()), Catch::Contains("gone.vtu"));
  write_text(dir / "e.pvtu", index_of({}));
  CHECK_THROWS_WITH(read_mesh((dir / "e.pvtu").string()), Catch::Contains("e.pvtu:3") && Catch::Contains("names no piece"));
  fs::copy_file(dir / "a_0.vtu", dir / "f.pvtu");
  CHECK_THROWS_WITH(read_mesh((dir / "f.pvtu").string()), Catch::Contains("not a parallel VTU"));
  // Pieces of different arrays.
  HexMesh g = cube_piece(1, true);
  (void)g.hex_attributes().add(keys::rank, 1);
  write_mesh(g, (dir / "g_1.vtu").string());
  write_text(dir / "g.pvtu", index_of({"a_0.vtu", "g_1.vtu"}));
  CHECK_THROWS_WITH(read_mesh((dir / "g.pvtu").string()), Catch::Contains("same arrays"));
  CHECK_THROWS_AS(write_mesh(m, (dir / "out.pvtu").string()), FormatError);
  fs::remove_all(dir);
}

TEST_CASE("mpi: p4est's partition: owned cells disjoint and covering, balanced by weight, ghosts the touching cells", "[dist][mpi]") {
  std::mt19937 rng(77);
  const int ranks = mpi_size();
  // Ten random grids of one-cell trees, then three of more than 1024 cells: trees of 2
  // cells a side, odd sides leaving octants outside the grid (weight 0, no cell, no ghost).
  const GridDims larger[] = {{33, 17, 3}, {70, 5, 5}, {129, 9, 1}};
  for (int trial = 0; trial < 13; ++trial) {
    const GridDims d = trial >= 10 ? larger[trial - 10]
                                   : GridDims{std::uniform_int_distribution<int>(1, 9)(rng), std::uniform_int_distribution<int>(1, 9)(rng),
                                              std::uniform_int_distribution<int>(1, 9)(rng)};
    INFO(d[0] << "x" << d[1] << "x" << d[2]);
    if (trial >= 10) CHECK(dist::forest_layout(d).level == 1);
    const std::size_t n = std::size_t(d[0] * d[1] * d[2]);
    std::vector<std::uint32_t> w(n);
    for (auto& x : w) x = std::uniform_int_distribution<std::uint32_t>(1, 60)(rng);  // up to a template's hexes
    const dist::CellPartition p = dist::partition_cells(MPI_COMM_WORLD, d, w);
    // Every rank's owned cells at rank 0.
    const int mine = static_cast<int>(p.owned.size());
    std::vector<int> counts(static_cast<std::size_t>(ranks)), offsets(static_cast<std::size_t>(ranks));
    MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    for (int r = 1; r < ranks; ++r) offsets[std::size_t(r)] = offsets[std::size_t(r - 1)] + counts[std::size_t(r - 1)];
    std::vector<std::uint32_t> all(static_cast<std::size_t>(offsets.back() + counts.back()));
    MPI_Allgatherv(p.owned.data(), mine, MPI_UINT32_T, all.data(), counts.data(), offsets.data(), MPI_UINT32_T, MPI_COMM_WORLD);
    std::vector<int> owner(n, -1);
    std::uint64_t total = 0, most = 0;
    for (int r = 0; r < ranks; ++r)
      for (int i = 0; i < counts[std::size_t(r)]; ++i) {
        const std::uint32_t h = all[std::size_t(offsets[std::size_t(r)] + i)];
        CHECK(owner[h] == -1);  // owned once
        owner[h] = r;
      }
    CHECK(std::count(owner.begin(), owner.end(), -1) == 0);  // every cell owned
    for (std::uint32_t x : w) total += x, most = std::max<std::uint64_t>(most, x);
    std::uint64_t sum = 0;
    for (std::uint32_t h : p.owned) sum += w[h];
    CHECK(sum == p.owned_weight);
    // p4est's weighted cut: each rank within one cell's weight of its even share.
    CHECK(double(sum) <= double(total) / ranks + double(most));
    // Ghosts: exactly the cells of other ranks sharing at least a corner with an owned cell.
    std::set<std::uint32_t> touching;
    for (std::uint32_t h : p.owned) {
      const int i = int(h % std::uint32_t(d[0])), j = int(h / std::uint32_t(d[0]) % std::uint32_t(d[1])),
                k = int(h / std::uint32_t(d[0] * d[1]));
      for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int a = i + di, b = j + dj, c = k + dk;
            if (a < 0 || b < 0 || c < 0 || a >= d[0] || b >= d[1] || c >= d[2]) continue;
            const std::uint32_t g = grid_hex(d, a, b, c);
            if (owner[g] != mpi_rank()) touching.insert(g);
          }
    }
    CHECK(std::vector<std::uint32_t>(touching.begin(), touching.end()) == p.ghosts);
    for (std::size_t g = 0; g < p.ghosts.size(); ++g) CHECK(p.ghost_owner[g] == owner[p.ghosts[g]]);
  }
}

namespace {

/// Case c refined by refine_to_pvtu on every rank into dir and, on rank 0, compared with
/// refine_grid: refused by both or by neither, else the same hexes and points, the ranks'
/// counts, conforming. Collective. Returns (on rank 0) whether the meshes were compared.
bool compare_with_one_process(const dfx::Case& c, int trial, const fs::path& dir) {
  INFO(c.text << " on " << mpi_size() << " ranks");
  const std::string out = (dir / ("case" + std::to_string(trial) + ".pvtu")).string();
  bool dist_failed = false;
  dist::DistRefineReport rep;
  try {
    rep = dist::refine_to_pvtu(MPI_COMM_WORLD, grid_of(c, trial), c.options, out, {}, c.text);
  } catch (const Error&) {
    dist_failed = true;
  }
  // The distributed check's face counts over all ranks (a face shared by two ranks is
  // counted by both), for the one-process mesh's face table below.
  std::uint64_t counts[3] = {rep.check.interior_faces, rep.check.shared_faces, rep.check.boundary_faces}, sums[3] = {};
  MPI_Allreduce(counts, sums, 3, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  if (mpi_rank() != 0) return false;
  bool one_failed = false;
  refine::RefineResult one;
  try {
    one = refine::refine_grid(grid_of(c, trial), c.options, c.text);
  } catch (const Error&) {
    one_failed = true;
  }
  CHECK(dist_failed == one_failed);  // refused by both or by neither
  if (one_failed || dist_failed) {
    CHECK_FALSE(fs::exists(out));
    return false;
  }
  const HexMesh glued = read_mesh(out);
  // Unit grid: one process's points keyed by where they are on the lattice of its finest
  // denominator (the half lattice after one level), the pieces' by the ids they carry
  // (Int32, or Float64 past 2^31). Perturbed grid (its family orders may differ from the
  // unit grid's: they follow template quality as placed): both keyed by their exact
  // coordinates, which the pieces must reproduce bit for bit.
  std::vector<std::int64_t> ids;
  if (const Attribute* a = glued.vertex_attributes().find(keys::global_node_id.name); a && a->is_int()) {
    for (const std::int32_t i : std::get<0>(a->values)) ids.push_back(i);
  } else {
    REQUIRE(a != nullptr);
    for (const double i : std::get<1>(a->values)) ids.push_back(static_cast<std::int64_t>(i));
  }
  const bool unit = trial % 2 == 0;
  const std::uint64_t scale = unit ? dfx::finest_scale(one.mesh) : 0;
  if (unit && c.options.levels == 1) CHECK(scale == 2);
  const std::vector<std::int64_t> one_keys =
      unit ? dfx::scaled_position_keys(c.dims, one.mesh, scale) : dfx::coordinate_keys(one.mesh);
  REQUIRE(std::count(one_keys.begin(), one_keys.end(), -1) == 0);
  const dfx::Records got = dfx::records(glued, unit ? ids : dfx::coordinate_keys(glued));
  const dfx::Records want = dfx::records(one.mesh, one_keys);
  CHECK(got.hexes == want.hexes);
  CHECK(got.points == want.points);
  CHECK(rep.total_hexes == one.mesh.n_hexes());
  // On the unit grid the ids the pieces carry are the keys of where the nodes are.
  if (unit) CHECK(ids == dfx::scaled_position_keys(c.dims, glued, scale));
  // Each hex's rank is the rank whose piece has it: the counts per rank.
  const auto& rank = glued.hex_attributes().get<std::int32_t>(keys::rank.name);
  for (int r = 0; r < mpi_size(); ++r)
    CHECK(std::uint64_t(std::count(rank.begin(), rank.end(), r)) == rep.hexes_per_rank[std::size_t(r)]);
  // Every face of the result paired by the distributed check (on the half lattice, or
  // the 2^D lattice of several levels) exactly as the one-process mesh's kernel has them.
  CHECK(sums[0] + sums[1] / 2 + sums[2] == one.mesh.n_faces());
  CHECK(sums[2] == one.mesh.n_boundary_faces());
  CHECK(sums[1] % 2 == 0);
  const ConformityReport check = check_conformity(glued);
  CHECK(check.conforming);
  CHECK(check.dangling_chords == 0);
  CHECK(check.boundary_euler == 2);
  return true;
}

}  // namespace

TEST_CASE("mpi: the pieces written in parallel, read back, are the one-process refinement", "[dist][mpi]") {
  const fs::path dir = shared_dir("equal");
  std::mt19937 rng(2502);  // the same cases on every rank
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) compared += compare_with_one_process(dfx::random_case(rng), trial, dir);
  if (mpi_rank() == 0) {
    CHECK(compared >= 50);
    fs::remove_all(dir);
  }
}

TEST_CASE("mpi: --levels 1 to 3 on random boxes and top:N, the pieces read back are the one-process refinement", "[dist][mpi]") {
  // Each rank count (1 alone, 2-4 as dist_mpi_np2..4) runs the same cases: 4 x 56 in all.
  const fs::path dir = shared_dir("levels");
  std::mt19937 rng(2505);  // the same cases on every rank
#ifdef HEXDUAL_TEST_SANITIZED
  const int trials = 12;
#else
  const int trials = 56;
#endif
  int compared = 0, deeper = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const dfx::Case c = dfx::random_levels_case(rng);
    const bool same = compare_with_one_process(c, trial, dir);
    compared += same;
    deeper += same && c.options.levels > 1;
  }
  if (mpi_rank() == 0) {
    CHECK(compared >= trials * 3 / 4);
    CHECK(deeper >= trials / 2);
    fs::remove_all(dir);
  }
}

TEST_CASE("mpi: grids of more than 1024 cells (trees of 2^L cells, octants outside the grid) refine as one process does",
          "[dist][mpi]") {
  // 1104 to 2640 cells: more than 1024 trees of one cell, so the trees are 2^L cells on a
  // side (L >= 1) and, with odd sides, some octants lie outside the grid.
  const fs::path dir = shared_dir("trees");
  std::mt19937 rng(2504);
#ifdef HEXDUAL_TEST_SANITIZED
  const int trials = 2;
#else
  const int trials = 6;
#endif
  int compared = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const dfx::Case c = dfx::random_case(rng, {23, 16, 3}, {33, 20, 4});
    CHECK(dist::forest_layout(c.dims).level >= 1);
    compared += compare_with_one_process(c, trial, dir);
  }
  if (mpi_rank() == 0) {
    CHECK(compared >= trials / 2);
    fs::remove_all(dir);
  }
}

TEST_CASE("mpi: refusals and a failed piece leave nothing written, on every rank alike", "[dist][mpi]") {
  const fs::path dir = shared_dir("refuse");
  refine::RefineOptions o;
  o.regions = {refine::parse_region("box:1-2,1-2,1-2")};
  const std::string out = (dir / "r.pvtu").string();
  o.levels = 0;
  CHECK_THROWS_WITH(dist::refine_to_pvtu(MPI_COMM_WORLD, dfx::unit_grid({4, 4, 4}), o, out), Catch::Contains("levels must be >= 1"));
  // 20 levels: the URZ of the last has 2^20 points per cell and axis, (2^22 + 1)^3 keys
  // on 4^3 cells, past Float64's 2^53 exact integers: refused before anything is built.
  o.levels = 20;
  const refine::CellCorners unit_corners = [](const refine::Cell& cell) {
    return refine::cell_corners(cell, [](std::int64_t i, std::int64_t j, std::int64_t k) { return Vec3{double(i), double(j), double(k)}; });
  };
  CHECK_THROWS_WITH(dist::refine_to_pvtu(MPI_COMM_WORLD, GridDims{4, 4, 4}, unit_corners, o, out), Catch::Contains("2^53"));
  o.levels = 1;
  o.smooth = SmoothOptions{};
  CHECK_THROWS_WITH(dist::refine_to_pvtu(MPI_COMM_WORLD, dfx::unit_grid({4, 4, 4}), o, out), Catch::Contains("--smooth"));
  o.smooth.reset();
  // An L prism keeps a concave zone: refused, naming --no-concave.
  refine::RefineOptions l;
  l.regions = {refine::parse_region("box:0-3,0-1,0-1"), refine::parse_region("box:0-1,0-3,0-1")};
  CHECK_THROWS_WITH(dist::refine_to_pvtu(MPI_COMM_WORLD, dfx::unit_grid({6, 6, 2}), l, out), Catch::Contains("--no-concave"));
  // At --levels 2 the first level refines the L's bounding box (the second level's
  // transition needs it: nesting) and the second keeps the L concave: refused.
  l.levels = 2;
  CHECK_THROWS_WITH(dist::refine_to_pvtu(MPI_COMM_WORLD, dfx::unit_grid({6, 6, 2}), l, out),
                    Catch::Contains("level 2 keeps the concave zone") && Catch::Contains("--no-concave"));
  // The last rank's piece cannot be written (a folder stands where it goes): every rank
  // throws, the pieces written are removed, no index.
  const int last = mpi_size() - 1;
  if (mpi_rank() == 0) fs::create_directories(dir / ("r_" + std::to_string(last) + ".vtu") / "x");
  MPI_Barrier(MPI_COMM_WORLD);
  CHECK_THROWS(dist::refine_to_pvtu(MPI_COMM_WORLD, dfx::unit_grid({4, 4, 4}), o, out));
  MPI_Barrier(MPI_COMM_WORLD);
  if (mpi_rank() == 0) {
    CHECK_FALSE(fs::exists(out));
    for (int r = 0; r < last; ++r) CHECK_FALSE(fs::exists(dir / ("r_" + std::to_string(r) + ".vtu")));
    fs::remove_all(dir);
  }
}

namespace {

/// Case `c`'s plan on the unit grid (nullopt when it has problems or block templates).
std::optional<refine::PlanOnly> box_plan(const dfx::Case& c) {
  refine::PlanOnly p = refine::plan_grid(dfx::unit_grid(c.dims), c.options);
  if (!p.problems.empty() || !p.plan.blocks.empty()) return std::nullopt;
  return p;
}

/// The weights partition_cells takes: the output hexes of each cell's template.
std::vector<std::uint32_t> output_hexes_per_cell(const refine::RefinementPlan& plan) {
  std::vector<std::uint32_t> w(plan.mask.size(), 1);
  for (std::size_t h = 0; h < w.size(); ++h)
    if (plan.mask[h]) w[h] = static_cast<std::uint32_t>(refine::refinement_table().find(plan.mask[h])->hexes.size());
  return w;
}

std::uint64_t sum_over_ranks(std::uint64_t x) {
  std::uint64_t s = 0;
  MPI_Allreduce(&x, &s, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  return s;
}

}  // namespace

TEST_CASE("mpi: the distributed check pairs every face of the pieces, as many as the one-process mesh has", "[dist][mpi]") {
  std::mt19937 rng(2503);  // the same cases on every rank
#ifdef HEXDUAL_TEST_SANITIZED
  const int trials = 10;
#else
  const int trials = 30;
#endif
  int checked = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const dfx::Case c = dfx::random_case(rng);
    INFO(c.text << " on " << mpi_size() << " ranks");
    const auto p = box_plan(c);
    if (!p) continue;
    const refine::LatticeMesh lm = refine::start_refinement(dfx::unit_grid(c.dims));
    const dist::CellPartition part = dist::partition_cells(MPI_COMM_WORLD, c.dims, output_hexes_per_cell(p->plan));
    const dist::Piece piece = dist::make_piece(lm, p->plan, part.owned);
    const HexMesh mesh = piece.cells.empty() ? HexMesh() : HexMesh(piece.points, piece.cells);
    const dist::PieceCheck check = dist::check_pieces(MPI_COMM_WORLD, c.dims, mesh, piece.keys, piece.source_cell, part);
    CHECK(check.all_problems == 0);
    CHECK(check.problems.empty());
    // The one-process mesh's own face count (HexMesh's face table): every interior face
    // is paired once, inside a piece or across two ranks (counted by each).
    const HexMesh one = refine::instantiate_plan(lm, p->plan, 1).mesh;
    const std::uint64_t interior = sum_over_ranks(check.interior_faces) + sum_over_ranks(check.shared_faces) / 2;
    CHECK(interior == one.n_faces() - one.n_boundary_faces());
    CHECK(sum_over_ranks(check.boundary_faces) == one.n_boundary_faces());
    if (mpi_size() == 1) CHECK(check.shared_faces == 0);
    ++checked;
  }
  CHECK(checked >= trials * 2 / 3);
}

TEST_CASE("the check of a piece's arrays names a face of three hexes, and refuses hexes out of cell order", "[dist]") {
  // A 3x2x2 unit grid refined in cell 0 (1 to 8, 36 interior faces in the cell) on one
  // rank: the URZ's hex at the grid's corner (key 0) given twice makes each of its three
  // faces inside the cell a face of three hexes; its three other faces lie on the domain
  // boundary, where they are now faces of two hexes (no cell across to miss them).
  const GridDims d{3, 2, 2};
  refine::RefineOptions o;
  o.regions = {refine::parse_region("box:0-0,0-0,0-0")};
  const refine::PlanOnly p = refine::plan_grid(dfx::unit_grid(d), o);
  REQUIRE(p.problems.empty());
  const refine::LatticeMesh lm = refine::start_refinement(dfx::unit_grid(d));
  const dist::CellPartition part = dist::partition_cells(MPI_COMM_SELF, d, output_hexes_per_cell(p.plan));
  dist::Piece piece = dist::make_piece(lm, p.plan, part.owned);
  REQUIRE(piece.source_cell[0] == 0);
  REQUIRE(p.plan.mask[0] == templates::kAllEdges);
  const dist::PieceCheck good = dist::check_pieces(MPI_COMM_SELF, d, piece.cells, piece.keys, piece.source_cell, part);
  CHECK(good.all_problems == 0);
  // As a HexMesh counts them: n_faces() - n_boundary_faces().
  const HexMesh mesh(piece.points, piece.cells);
  CHECK(good.interior_faces == mesh.n_faces() - mesh.n_boundary_faces());
  CHECK(good.boundary_faces == mesh.n_boundary_faces());
  const auto corner = std::find_if(piece.cells.begin(), piece.cells.end(), [&](const HexCell& c) {
    return std::any_of(c.begin(), c.end(), [&](std::uint32_t v) { return piece.keys[v] == 0; });
  });
  REQUIRE(corner != piece.cells.end());
  REQUIRE(piece.source_cell[std::size_t(corner - piece.cells.begin())] == 0);
  const HexCell twice = *corner;
  piece.cells.insert(piece.cells.begin() + 1, twice);
  piece.source_cell.insert(piece.source_cell.begin() + 1, 0);
  const dist::PieceCheck bad = dist::check_pieces(MPI_COMM_SELF, d, piece.cells, piece.keys, piece.source_cell, part);
  CHECK(bad.problem_count == 3);
  REQUIRE_FALSE(bad.problems.empty());
  CHECK(bad.problems.front().starts_with("rank 0: face (keys"));
  CHECK(bad.problems.front().ends_with("of cell 0,0,0 is a face of 3 hexes"));
  // The hexes of cell 0 split by another cell's: refused, not misread.
  std::swap(piece.cells[1], piece.cells.back());
  std::swap(piece.source_cell[1], piece.source_cell.back());
  CHECK_THROWS_WITH(dist::check_pieces(MPI_COMM_SELF, d, piece.cells, piece.keys, piece.source_cell, part),
                    Catch::Contains("not together, in ascending cell order"));
}

TEST_CASE("mpi: a broken piece is reported naming both ranks", "[dist][mpi]") {
  // A 6x4x4 unit grid refined in a corner box; the last rank drops the hexes of one of its
  // cells that touches another rank's cell across a face (one rank: any cell with an owned
  // face neighbour).
  const GridDims d{6, 4, 4};
  refine::RefineOptions o;
  o.regions = {refine::parse_region("box:0-1,0-1,0-1")};
  const refine::PlanOnly p = refine::plan_grid(dfx::unit_grid(d), o);
  REQUIRE(p.problems.empty());
  const refine::LatticeMesh lm = refine::start_refinement(dfx::unit_grid(d));
  const dist::CellPartition part = dist::partition_cells(MPI_COMM_WORLD, d, output_hexes_per_cell(p.plan));
  dist::Piece piece = dist::make_piece(lm, p.plan, part.owned);
  const int last = mpi_size() - 1;
  // The dropped cell and the rank across its face (-1: none yet), the same on every rank.
  int dropped = -1, across = -1;
  if (mpi_rank() == last) {
    for (std::uint32_t h : part.owned) {
      const int i = int(h % 6), j = int(h / 6 % 4), k = int(h / 24);
      for (int f = 0; f < 6 && dropped < 0; ++f) {
        std::array<int, 3> n{i, j, k};
        n[std::size_t(f / 2)] += f % 2 ? 1 : -1;
        if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= 6 || n[1] >= 4 || n[2] >= 4) continue;
        const std::uint32_t nh = grid_hex(d, n[0], n[1], n[2]);
        const auto g = std::lower_bound(part.ghosts.begin(), part.ghosts.end(), nh);
        if (g != part.ghosts.end() && *g == nh) {
          dropped = int(h), across = part.ghost_owner[std::size_t(g - part.ghosts.begin())];
        } else if (mpi_size() == 1) {
          dropped = int(h), across = last;
        }
      }
      if (dropped >= 0) break;
    }
    REQUIRE(dropped >= 0);
    std::size_t kept = 0;
    for (std::size_t h = 0; h < piece.cells.size(); ++h)
      if (piece.source_cell[h] != dropped) {
        piece.cells[kept] = piece.cells[h];
        piece.source_cell[kept++] = piece.source_cell[h];
      }
    piece.cells.resize(kept);
    piece.source_cell.resize(kept);
  }
  MPI_Bcast(&across, 1, MPI_INT, last, MPI_COMM_WORLD);
  const HexMesh mesh = piece.cells.empty() ? HexMesh() : HexMesh(piece.points, piece.cells);
  const dist::PieceCheck check = dist::check_pieces(MPI_COMM_WORLD, d, mesh, piece.keys, piece.source_cell, part);
  CHECK(check.all_problems > 0);
  // The rank across names its own face and the broken rank ("rank A: ... no match on rank B").
  if (mpi_rank() == across) {
    REQUIRE_FALSE(check.problems.empty());
    const std::string want = across == last ? "(rank " + std::to_string(last) + ")" : "no match on rank " + std::to_string(last);
    CHECK(std::any_of(check.problems.begin(), check.problems.end(), [&](const std::string& s) {
      return s.starts_with("rank " + std::to_string(across) + ": face (keys") && s.find(want) != std::string::npos;
    }));
  }
  // Through refine_to_pvtu a conforming case passes the same check (no problem anywhere).
  const fs::path dir = shared_dir("check");
  const dist::DistRefineReport rep = dist::refine_to_pvtu(MPI_COMM_WORLD, dfx::unit_grid(d), o, (dir / "ok.pvtu").string());
  CHECK(rep.check.all_problems == 0);
  CHECK(sum_over_ranks(rep.check.shared_faces) % 2 == 0);
  // The phases' peak resident sets: a peak never falls, and the last is the run's.
  CHECK(rep.peak_rss_input > 0);
  CHECK(rep.peak_rss_input <= rep.peak_rss_plan);
  CHECK(rep.peak_rss_plan <= rep.peak_rss_partition);
  CHECK(rep.peak_rss_partition <= rep.peak_rss_piece);
  CHECK(rep.peak_rss_piece <= rep.peak_rss_instantiate);
  CHECK(rep.peak_rss_instantiate <= rep.peak_rss_bytes);
  MPI_Barrier(MPI_COMM_WORLD);
  if (mpi_rank() == 0) fs::remove_all(dir);
}
