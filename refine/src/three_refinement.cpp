// The 3-refinement baseline (thesis Figure 3-2, Schneiders-style): every URZ cell split
// 1 to 27, every cell sharing a face with the URZ gets the 13-hex face transition, every
// cell sharing only an edge the 5-hex edge transition; one transition layer, no pairing
// rule. Templates come from the library's family "3-refinement" by split mask (edges split
// in thirds), placed by the parent's trilinear map and welded by exact keys: the parent
// entity a node lies on and its position there in a canonical frame (an edge from its
// lower vertex id; a face from its lowest vertex id towards the lower of that corner's two
// neighbours), on a lattice of twelfths.
#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "hexdual/core/error.hpp"
#include "hexdual/refine/refine.hpp"

#include "carry.hpp"
#include "levels.hpp"
#include "three_refinement.hpp"

namespace hexdual::refine {

namespace {

constexpr int kL = 12;  // common lattice: twelfths hold the templates' thirds and halves

const templates::PlacementTable& three_table() {
  static const templates::PlacementTable table(templates::default_library(), "3-refinement");
  return table;
}

/// Exact key of a template point in its parent: what entity it lies on and where.
std::uint64_t node_key(const HexMesh& m, HexId h, const std::array<int, 3>& q, std::uint32_t interior_index,
                       std::uint64_t& interior_counter, bool& corner, VertexId& corner_vertex) {
  corner = false;
  int on[3], bound = 0;
  for (int a = 0; a < 3; ++a) {
    on[a] = (q[static_cast<std::size_t>(a)] == 0 || q[static_cast<std::size_t>(a)] == kL) ? 1 : 0;
    bound += on[a];
  }
  const HexCell& c = m.cell(h);
  auto corner_of = [&](int x, int y, int z) { return hex::corner_at(x, y, z); };
  if (bound == 3) {
    corner = true;
    corner_vertex = VertexId(c[static_cast<std::size_t>(corner_of(q[0] / kL, q[1] / kL, q[2] / kL))]);
    return 0;
  }
  if (bound == 2) {
    int axis = 0;
    while (on[axis]) ++axis;
    int lo[3];
    for (int a = 0; a < 3; ++a) lo[a] = a == axis ? 0 : q[static_cast<std::size_t>(a)] / kL;
    const int cl = corner_of(lo[0], lo[1], lo[2]);
    int hi[3] = {lo[0], lo[1], lo[2]};
    hi[axis] = 1;
    const int ch = corner_of(hi[0], hi[1], hi[2]);
    const int e = hex::kCornerEdges[cl][axis];
    int t = q[static_cast<std::size_t>(axis)];
    if (c[static_cast<std::size_t>(cl)] > c[static_cast<std::size_t>(ch)]) t = kL - t;
    return (std::uint64_t{1} << 62) | (std::uint64_t{m.edge(h, e).idx()} << 10) | static_cast<std::uint64_t>(t);
  }
  if (bound == 1) {
    int axis = 0;
    while (!on[axis]) ++axis;
    const int f = hex::face_of(axis, q[static_cast<std::size_t>(axis)] / kL);
    // Canonical frame: origin at the face corner with the lowest vertex id, u towards the
    // lower-id one of its two neighbours in the face.
    const auto& fc = hex::kFaceCorners[static_cast<std::size_t>(f)];
    int o = 0;
    for (int i = 1; i < 4; ++i)
      if (c[static_cast<std::size_t>(fc[static_cast<std::size_t>(i)])] < c[static_cast<std::size_t>(fc[static_cast<std::size_t>(o)])]) o = i;
    const int n1 = fc[static_cast<std::size_t>((o + 1) % 4)], n3 = fc[static_cast<std::size_t>((o + 3) % 4)];
    const int origin = fc[static_cast<std::size_t>(o)];
    const int towards = c[static_cast<std::size_t>(n1)] < c[static_cast<std::size_t>(n3)] ? n1 : n3;
    int u_axis = 0;
    while (hex::kCornerCoords[origin][u_axis] == hex::kCornerCoords[towards][u_axis]) ++u_axis;
    const int v_axis = 3 - axis - u_axis;
    const int u = std::abs(q[static_cast<std::size_t>(u_axis)] - hex::kCornerCoords[origin][u_axis] * kL);
    const int v = std::abs(q[static_cast<std::size_t>(v_axis)] - hex::kCornerCoords[origin][v_axis] * kL);
    return (std::uint64_t{2} << 62) | (std::uint64_t{m.face(h, f).idx()} << 10) | static_cast<std::uint64_t>(u * 32 + v);
  }
  (void)interior_index;
  return (std::uint64_t{3} << 62) | interior_counter++;
}

/// The welded node of each key: edge and face nodes by the entity and a slot (an edge's
/// two third points; a face's 4 inner points of a 3x3 split, or the 2 of a one-edge
/// pattern), in arrays over the entities met (a compact index per entity on its first
/// meeting), any other position by a hash map. Interior nodes are never shared.
class NodeWelder {
 public:
  NodeWelder(std::size_t n_edges, std::size_t n_faces) : edge_(n_edges, kNone), face_(n_faces, kNone) {}

  /// Where the node of `key` (an edge or face key of node_key) is recorded: kNone until
  /// the caller makes it. Valid until the next call.
  std::uint32_t* find(std::uint64_t key) {
    const auto type = key >> 62;
    const auto entity = static_cast<std::uint32_t>((key >> 10) & ((std::uint64_t{1} << 52) - 1));
    const int pos = static_cast<int>(key & 1023);
    int slot = -1;
    if (type == 1 && (pos == 4 || pos == 8)) {
      slot = pos / 4 - 1;
      return &slot_of(edge_, edge_slots_, entity, 2)[slot];
    }
    if (type == 2) {
      const int u = pos / 32, v = pos % 32;
      if ((u == 4 || u == 8) && (v == 4 || v == 8)) slot = (u / 4 - 1) * 2 + (v / 4 - 1);
      else if (u == 6 && (v == 4 || v == 8)) slot = v / 4 - 1;
      else if (v == 6 && (u == 4 || u == 8)) slot = u / 4 - 1;
      if (slot >= 0) return &slot_of(face_, face_slots_, entity, 4)[slot];
    }
    return &other_.try_emplace(key, kNone).first->second;
  }

  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

 private:
  std::uint32_t* slot_of(std::vector<std::uint32_t>& compact, std::vector<std::uint32_t>& slots, std::uint32_t entity, int n) {
    std::uint32_t& c = compact[entity];
    if (c == kNone) {
      c = static_cast<std::uint32_t>(slots.size() / static_cast<std::size_t>(n));
      slots.insert(slots.end(), static_cast<std::size_t>(n), kNone);
    }
    return slots.data() + static_cast<std::size_t>(c) * static_cast<std::size_t>(n);
  }

  std::vector<std::uint32_t> edge_, face_, edge_slots_, face_slots_;
  std::unordered_map<std::uint64_t, std::uint32_t> other_;
};

}  // namespace

const templates::Placement* impl::three_placement(EdgeMask m) { return three_table().find(m); }

HexMesh impl::three_refined_mesh(const HexMesh& in, std::span<const char> split, int level, std::vector<std::size_t>& uses,
                                 const std::string& subject) {
  const auto& table = three_table();
  const auto lib = templates::default_library();
  uses.assign(lib.size(), 0);
  detail::BigVector<Vec3> points(in.points().begin(), in.points().end());
  detail::BigVector<HexCell> cells;
  std::vector<std::uint32_t> parent;
  std::vector<std::int32_t> tmpl;
  // Per input hex: its placement (nullptr: copied) and its first child, for the side sets.
  std::vector<const templates::Placement*> placed(in.n_hexes(), nullptr);
  std::vector<std::uint32_t> first_child(in.n_hexes() + 1, 0);
  NodeWelder nodes(in.n_edges(), in.n_faces());
  std::uint64_t interior = 0;
  std::vector<std::uint32_t> ids;
  for (std::uint32_t hh = 0; hh < in.n_hexes(); ++hh) {
    const HexId h(hh);
    first_child[hh] = static_cast<std::uint32_t>(cells.size());
    EdgeMask m = 0;
    for (int e = 0; e < hex::kEdges; ++e)
      if (split[in.edge(h, e).idx()]) m = static_cast<EdgeMask>(m | (1u << e));
    if (m == 0) {
      cells.push_back(in.cell(h));
      parent.push_back(hh);
      tmpl.push_back(-1);
      continue;
    }
    const templates::Placement* p = table.find(m);
    if (!p)
      throw RefineError(subject + ": hex " + std::to_string(hh) + " has split mask " +
                        templates::to_bits(templates::SplitPattern(m)) +
                        ", which no 3-refinement template fills (boxes too close together?)");
    placed[hh] = p;
    const int scale = kL / p->tmpl->lattice;
    const HexPoints hp = in.hex_points(h);
    ids.resize(p->local.size());
    for (std::size_t i = 0; i < p->local.size(); ++i) {
      const std::array<int, 3> q{p->local[i][0] * scale, p->local[i][1] * scale, p->local[i][2] * scale};
      bool corner = false;
      VertexId cv;
      const std::uint64_t key = node_key(in, h, q, static_cast<std::uint32_t>(i), interior, corner, cv);
      if (corner) {
        ids[i] = cv.idx();
        continue;
      }
      // Interior nodes (key type 3) belong to this hex alone: never looked up.
      std::uint32_t* id = (key >> 62) == 3 ? nullptr : nodes.find(key);
      if (!id || *id == NodeWelder::kNone) {
        const auto fresh = static_cast<std::uint32_t>(points.size());
        points.push_back(trilinear(hp, p->uvw[i]));
        if (id) *id = fresh;
        ids[i] = fresh;
      } else {
        ids[i] = *id;
      }
    }
    const auto tid = static_cast<std::int32_t>(p->index);
    ++uses[static_cast<std::size_t>(tid)];
    for (const HexCell& tc : p->hexes) {
      HexCell out{};
      for (std::size_t k = 0; k < 8; ++k) out[k] = ids[tc[k]];
      cells.push_back(out);
      parent.push_back(hh);
      tmpl.push_back(tid);
    }
  }
  first_child[in.n_hexes()] = static_cast<std::uint32_t>(cells.size());
  AttributeSet attrs = impl::carry_hex_attributes(in.hex_attributes(), parent, tmpl, level);
  HexMesh out;
  try {
    out = HexMesh(std::move(points), std::move(cells));
  } catch (const TopologyError& e) {
    throw RefineError(subject + ": the templates do not fit together (" + e.what() + ")");
  }
  out.hex_attributes() = std::move(attrs);
  out.side_sets() = impl::carried_side_sets(in, placed, first_child);  // side sets follow their faces
  out.node_sets() = in.node_sets();
  return out;
}

LatticeMesh refine_three(const LatticeMesh& lm, std::span<const CellBox> zones, int level, std::vector<std::size_t>& uses) {
  const HexMesh& in = lm.mesh;
  // Split edges: every edge of a URZ cell (in thirds).
  std::vector<char> split(in.n_edges(), 0);
  for (const CellBox& b : zones)
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i) {
          const HexId h = lm.hex_at({i, j, k});
          if (!h.is_valid()) throw Error("refine: zone " + b.str() + " holds a cell that is not of the finest lattice");
          for (int e = 0; e < hex::kEdges; ++e) split[in.edge(h, e).idx()] = 1;
        }
  LatticeMesh out;
  out.base_dims = lm.base_dims;
  out.resolution = lm.resolution;
  out.mesh = impl::three_refined_mesh(in, split, level, uses, "refine (3-refinement)");
  // The result is not a lattice at a power of two: no cell of it is a lattice cell.
  out.cell.assign(out.mesh.n_hexes(), Cell{kNoCell, kNoCell, kNoCell});
  out.index_cells();
  return out;
}

LatticeMesh impl::three_refinement_level(const LevelRun& run, const LatticeMesh& lm, int level, IterationReport& it,
                                         Stopwatch& clock) {
  const std::vector<char> marked = mark_region(lm, run.options.regions);
  it.plan.resolution = lm.resolution;
  it.plan.dims = lm.dims();
  // 3-refinement has no pairing rule and needs boxes.
  const std::vector<CellBox> boxes = close_region(lm, marked, run.options.closure, it.closure, false);
  for (const CellBox& b : boxes) {
    Zone z;
    z.urz = b;
    it.plan.zones.push_back(z);
  }
  it.seconds_plan = clock.lap();
  return refine_three(lm, boxes, level, it.plan.template_uses);
}

}  // namespace hexdual::refine
