// The 2-refinement rule on the mesh's own sheets (dual_plan.hpp).
#include "dual_plan.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <optional>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/bipartite.hpp>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"

namespace hexdual::refine::impl {

namespace {

/// The planner's region- and mesh-sized arrays: big ones on reused huge-page blocks
/// (core/memory.hpp), so closure's rounds do not pay the kernel for fresh pages each time.
template <class T>
using Big = detail::BigVector<T>;
/// The same for arrays every entry of which is written before it is read (no fill).
template <class T>
using Buffer = detail::BigBuffer<T>;

/// The root of x in the union-find of parents `up` (path halving): the least member of its
/// set, whatever the order of the joins (join_sets keeps it so).
template <class Parents>
std::uint32_t find_root(Parents& up, std::uint32_t x) {
  while (up[x] != x) {
    up[x] = up[up[x]];
    x = up[x];
  }
  return x;
}

template <class Parents>
void join_sets(Parents& up, std::uint32_t a, std::uint32_t b) {
  a = find_root(up, a);
  b = find_root(up, b);
  if (a != b) up[std::max(a, b)] = std::min(a, b);
}

/// Union-find with path halving.
class Forest {
 public:
  explicit Forest(std::size_t n) : up_(n) { std::iota(up_.begin(), up_.end(), std::uint32_t{0}); }
  std::uint32_t find(std::uint32_t x) { return find_root(up_, x); }
  void join(std::uint32_t a, std::uint32_t b) { join_sets(up_, a, b); }
  /// Joins root x (a set of its own) under the lesser root r: what join(x, r) does, without the finds.
  void adopt(std::uint32_t x, std::uint32_t r) { up_[x] = r; }
  [[nodiscard]] bool is_root(std::uint32_t x) const { return up_[x] == x; }

 private:
  Buffer<std::uint32_t> up_;
};

constexpr std::size_t kPairingCandidates = 8;

constexpr std::uint32_t slot(std::uint32_t h, int f) { return 6 * h + static_cast<std::uint32_t>(f); }
constexpr std::uint32_t element(std::uint32_t h, int g) { return 3 * h + static_cast<std::uint32_t>(g); }

/// Local edge of hex n that is mesh edge e (-1: none).
int local_edge(const HexMesh& mesh, std::uint32_t n, EdgeId e) {
  for (int le = 0; le < hex::kEdges; ++le)
    if (mesh.edge(HexId(n), le) == e) return le;
  return -1;
}

/// Local face of hex n that is mesh face f (-1: none).
int local_face(const HexMesh& mesh, std::uint32_t n, FaceId f) {
  for (int lf = 0; lf < hex::kFaces; ++lf)
    if (mesh.face(HexId(n), lf) == f) return lf;
  return -1;
}

/// The local edge of h of axis `axis` on both local faces f1 and f2 (-1: none).
constexpr int search_edge_on_faces(int axis, int f1, int f2) {
  for (int q = 0; q < 4; ++q) {
    const int le = 4 * axis + q;
    const auto& ef = hex::kEdgeFaces[static_cast<std::size_t>(le)];
    if ((ef[0] == f1 || ef[1] == f1) && (ef[0] == f2 || ef[1] == f2)) return le;
  }
  return -1;
}
/// Its answers, read off kEdgeFaces once at compile time (the sheet joins ask millions of times).
constexpr auto kEdgeOnFaces = [] {
  std::array<std::array<std::array<std::int8_t, hex::kFaces>, hex::kFaces>, 3> t{};
  for (int a = 0; a < 3; ++a)
    for (int f1 = 0; f1 < hex::kFaces; ++f1)
      for (int f2 = 0; f2 < hex::kFaces; ++f2)
        t[static_cast<std::size_t>(a)][static_cast<std::size_t>(f1)][static_cast<std::size_t>(f2)] =
            static_cast<std::int8_t>(search_edge_on_faces(a, f1, f2));
  return t;
}();
constexpr int edge_on_faces(int axis, int f1, int f2) {
  return kEdgeOnFaces[static_cast<std::size_t>(axis)][static_cast<std::size_t>(f1)][static_cast<std::size_t>(f2)];
}

/// Which side (0, 1) of element (n, g) holds vertex v (a corner of n).
int side_holding(const HexMesh& mesh, std::uint32_t n, int g, std::uint32_t v) {
  const HexCell& c = mesh.cell(HexId(n));
  for (int k = 0; k < 8; ++k)
    if (c[static_cast<std::size_t>(k)] == v) return hex::kCornerCoords[static_cast<std::size_t>(k)][static_cast<std::size_t>(g)];
  return -1;
}

/// Hexes from hex n, entered across its local face `entry`, straight on along the chord
/// (across the opposite faces) to the domain boundary; `cap` when farther.
std::uint32_t chord_to_boundary(const HexMesh& mesh, std::uint32_t n, int entry, std::uint32_t cap) {
  for (std::uint32_t steps = 1; steps < cap; ++steps) {
    const int exit = hex::opposite_face(entry);
    const HexId next = mesh.neighbour(HexId(n), exit);
    if (!next.is_valid()) return steps;
    entry = local_face(mesh, next.idx(), mesh.face(HexId(n), exit));
    n = next.idx();
  }
  return cap;
}

constexpr std::uint32_t kOut = std::numeric_limits<std::uint32_t>::max();

/// Union-find over the pairing graph's vertices that also keeps each vertex's colour
/// parity to its root (path halving; the root of a component is its least vertex): a
/// 2-colouring built edge by edge, in near-linear time, with no graph stored.
class ParityForest {
 public:
  explicit ParityForest(std::size_t n) : up_(n), parity_(n, 0) { std::iota(up_.begin(), up_.end(), std::uint32_t{0}); }
  /// The root of x and x's parity to it.
  std::pair<std::uint32_t, char> find(std::uint32_t x) {
    char p = 0;
    while (up_[x] != x) {
      const std::uint32_t y = up_[x];
      parity_[x] = static_cast<char>(parity_[x] ^ parity_[y]);
      up_[x] = up_[y];
      p = static_cast<char>(p ^ parity_[x]);
      x = up_[x];
    }
    return {x, p};
  }
  /// An edge a-b (their colours differ); false when it closes an odd cycle.
  bool join_apart(std::uint32_t a, std::uint32_t b) {
    const auto [ra, pa] = find(a);
    const auto [rb, pb] = find(b);
    if (ra == rb) return pa != pb;
    const std::uint32_t lo = std::min(ra, rb), hi = std::max(ra, rb);
    up_[hi] = lo;
    parity_[hi] = static_cast<char>(pa ^ pb ^ 1);
    return true;
  }

 private:
  Buffer<std::uint32_t> up_;
  Big<char> parity_;
};

/// The order-independent part: pieces, side layers, stacks, the colouring. Its arrays are
/// over U's hexes only (their local index u: hexes[u] is the u-th hex of U in the mesh's
/// order, index[h] = u), so a plan costs the region, not the mesh.
struct Reading {
  Big<std::uint32_t> hexes;     // U's hexes, increasing
  Big<std::uint32_t> index;     // per mesh hex: its local index in `hexes`, kOut outside U
  Buffer<std::uint32_t> layer;  // per slot of a U hex (local): its side layer (dense id)
  Buffer<std::int32_t> stack;   // per element of a U hex (local): its stack (dense id)
  Buffer<char> on;              // per slot of a U hex (local): its side layer is on (a row)
  std::size_t pieces = 0, layers = 0, stacks = 0;
  /// Per element of a U hex (local): its class (dense id), the pieces joined across on
  /// layers: a row's two pieces, which U-turn together and so pass the transition alike.
  /// The order ranks classes (on a grid box a class is two neighbouring pieces of one family).
  Buffer<std::int32_t> cls;
  Big<std::int32_t> class_stack;  ///< per class: its stack
  /// Per mesh edge of U: the hexes outside U that have it (SheetJoins::outside_at_edge).
  std::span<const std::uint32_t> outside_at_edge;
  /// Per mesh vertex of U: the hexes outside U that have it; a border vertex when non-zero.
  std::span<const std::uint32_t> outside_at_vertex;
  /// U's hexes with a border vertex, increasing: the only ones with a face, an edge or a
  /// node on U's border (every hex around the others is in U).
  std::span<const std::uint32_t> border_hexes;
  std::vector<DualProblem> problems;    // pairing
  /// With count_conflicts: the elements a breadth-first 2-colouring of the pairing graph
  /// (from the on vertex, then each other component) leaves with both sides alike (0 exactly
  /// when it pairs): how far from pairing, for closure to compare growths.
  std::size_t conflicts = 0;
  [[nodiscard]] std::uint32_t slot_of(std::uint32_t h, int f) const { return slot(index[h], f); }
  [[nodiscard]] std::uint32_t element_of(std::uint32_t h, int g) const { return element(index[h], g); }
};

/// Elements of a 2-colouring by breadth-first search whose two ends get one colour.
template <class Graph>
std::size_t colouring_conflicts(const Graph& graph, std::size_t start) {
  const std::size_t nv = boost::num_vertices(graph);
  std::vector<int> colour(nv, -1);
  std::vector<std::size_t> queue;
  std::size_t conflicts = 0;
  auto search = [&](std::size_t root) {
    colour[root] = 0;
    queue.assign(1, root);
    for (std::size_t i = 0; i < queue.size(); ++i) {
      const std::size_t u = queue[i];
      for (auto [e, end] = boost::out_edges(u, graph); e != end; ++e) {
        const std::size_t v = boost::target(*e, graph);
        if (colour[v] < 0) {
          colour[v] = 1 - colour[u];
          queue.push_back(v);
        } else if (colour[v] == colour[u] && u <= v) {
          ++conflicts;  // each edge once (a loop too)
        }
      }
    }
  };
  search(start);
  for (std::size_t v = 0; v < nv; ++v)
    if (colour[v] < 0) search(v);
  return conflicts;
}

/// The joins across the face F of hex h (local face nf of its neighbour n, both in U): the
/// sides F and nf are one, and so are, for each group g whose edges F holds, the pieces of
/// (h, g) and of n's group holding them, and the sides of (h, g) and those of n holding F's
/// other edges.
void join_across(const HexMesh& mesh, SheetJoins& joins, std::uint32_t h, int F, std::uint32_t n, int nf) {
  join_sets(joins.side_up, slot(h, F), slot(n, nf));
  // The local edge of n that is each edge of F (F's edges are nf's edges).
  std::array<int, hex::kEdges> in_n{};
  for (const int le : hex::kFaceEdges[static_cast<std::size_t>(F)]) {
    const EdgeId e = mesh.edge(HexId(h), le);
    for (const int nle : hex::kFaceEdges[static_cast<std::size_t>(nf)])
      if (mesh.edge(HexId(n), nle) == e) in_n[static_cast<std::size_t>(le)] = nle;
  }
  const int a = hex::face_axis(F);
  for (int g = 0; g < 3; ++g) {
    if (g == a) continue;
    const int b = 3 - g - a;
    const int ng = hex::edge_axis(in_n[static_cast<std::size_t>(edge_on_faces(g, F, F))]);
    join_sets(joins.piece_up, element(h, g), element(n, ng));
    for (int t = 0; t < 2; ++t) {
      const int nle = in_n[static_cast<std::size_t>(edge_on_faces(b, F, hex::face_of(g, t)))];
      const auto& nef = hex::kEdgeFaces[static_cast<std::size_t>(nle)];
      const int nside = hex::face_axis(nef[0]) == ng ? nef[0] : nef[1];
      join_sets(joins.side_up, slot(h, hex::face_of(g, t)), slot(n, nside));
    }
  }
}

/// Brings `joins` to U: the joins across every face two hexes of U share, made only for the
/// hexes of U not joined yet (each shared face once, from its lesser hex as a fresh reading
/// would). A U without one of the joined hexes is joined afresh.
void update_joins(const HexMesh& mesh, std::span<const char> U, std::span<const std::uint32_t> hexes, SheetJoins& joins) {
  if (joins.joined.size() != mesh.n_hexes()) throw Error("plan_dual: the sheet joins are for another mesh");
  if (std::any_of(joins.joined_hexes.begin(), joins.joined_hexes.end(), [&](std::uint32_t h) { return !U[h]; })) joins.clear();
  const std::size_t before = joins.joined_hexes.size();
  for (const std::uint32_t h : hexes)
    if (!joins.joined[h]) joins.joined_hexes.push_back(h);
  const std::span<const std::uint32_t> fresh(joins.joined_hexes.data() + before, joins.joined_hexes.size() - before);
  // joined[x] is still 0 for the fresh hexes: a face between two of them is joined from
  // its lesser hex, a face between a fresh and an earlier one from the lesser of the two.
  for (const std::uint32_t h : fresh)
    for (int F = 0; F < hex::kFaces; ++F) {
      const HexId n = mesh.neighbour(HexId(h), F);
      if (!n.is_valid() || !U[n.idx()]) continue;
      const std::uint32_t x = n.idx();
      const int xf = local_face(mesh, x, mesh.face(HexId(h), F));
      if (x > h) join_across(mesh, joins, h, F, x, xf);
      else if (joins.joined[x]) join_across(mesh, joins, x, xf, h, F);
    }
  for (const std::uint32_t h : fresh) joins.joined[h] = 1;
}

/// Brings joins' border counts to its joined hexes (U, after update_joins): the hexes that
/// joined since the last count leave the counts of their vertices and edges, and the
/// border hexes are the earlier ones still on the border and the new ones on it, merged.
void update_border(const HexMesh& mesh, SheetJoins& joins) {
  Big<std::uint32_t>& at_vertex = joins.outside_at_vertex;
  Big<std::uint32_t>& at_edge = joins.outside_at_edge;
  if (!joins.counts_made) {
    at_vertex.assign(mesh.n_vertices(), 0);
    at_edge.assign(mesh.n_edges(), 0);
    for (std::uint32_t v = 0; v < mesh.n_vertices(); ++v)
      at_vertex[v] = static_cast<std::uint32_t>(mesh.vertex_hexes(VertexId(v)).size());
    for (const HexId h : mesh.hexes())
      for (int le = 0; le < hex::kEdges; ++le) ++at_edge[mesh.edge(h, le).idx()];
    joins.border_hexes.clear();
    joins.counted = 0;
    joins.counts_made = true;
  }
  const std::span<const std::uint32_t> fresh(joins.joined_hexes.data() + joins.counted, joins.joined_hexes.size() - joins.counted);
  for (const std::uint32_t h : fresh) {
    for (const std::uint32_t v : mesh.cell(HexId(h))) --at_vertex[v];
    for (int le = 0; le < hex::kEdges; ++le) --at_edge[mesh.edge(HexId(h), le).idx()];
  }
  joins.counted = joins.joined_hexes.size();
  auto on_border = [&](std::uint32_t h) {
    const HexCell& cell = mesh.cell(HexId(h));
    return std::any_of(cell.begin(), cell.end(), [&](std::uint32_t v) { return at_vertex[v] != 0; });
  };
  Big<std::uint32_t> entered;
  for (const std::uint32_t h : fresh)
    if (on_border(h)) entered.push_back(h);
  std::sort(entered.begin(), entered.end());
  Big<std::uint32_t>& border = joins.border_hexes;
  border.erase(std::remove_if(border.begin(), border.end(), [&](std::uint32_t h) { return !on_border(h); }), border.end());
  const std::size_t kept = border.size();
  border.insert(border.end(), entered.begin(), entered.end());
  std::inplace_merge(border.begin(), border.begin() + static_cast<std::ptrdiff_t>(kept), border.end());
}

Reading read_sheets(const HexMesh& mesh, std::span<const char> U, SheetJoins& joins, bool count_conflicts = false) {
  const auto nh = static_cast<std::uint32_t>(mesh.n_hexes());
  Reading r;
  r.index.assign(nh, kOut);
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h]) {
      r.index[h] = static_cast<std::uint32_t>(r.hexes.size());
      r.hexes.push_back(h);
    }
  const auto nu = static_cast<std::uint32_t>(r.hexes.size());
  update_joins(mesh, U, r.hexes, joins);
  // Local ids keep the mesh's order, so the roots (the least id) and the dense ids numbered
  // by first appearance are those of the mesh-wide joins.
  Forest piece(3 * std::size_t{nu});
  for (std::uint32_t e = 0; e < 3 * nu; ++e) {
    const std::uint32_t x = element(r.hexes[e / 3], static_cast<int>(e % 3));
    const std::uint32_t root = find_root(joins.piece_up, x);
    joins.piece_up[x] = root;  // straight to its root: the next round's find is short
    const std::uint32_t local = r.element_of(root / 3, static_cast<int>(root % 3));
    // e is still a set of its own (only lesser elements were joined) and its root is the
    // lesser `local`, a root already.
    if (local != e) piece.adopt(e, local);
  }
  // Stacks: side layers joined by elements. Dense ids for layers and stacks.
  r.layer.resize(6 * std::size_t{nu});  // every slot's written below
  {
    Big<std::uint32_t> layer_id(6 * std::size_t{nu}, kOut);
    for (std::uint32_t sl = 0; sl < 6 * nu; ++sl) {
      const std::uint32_t x = slot(r.hexes[sl / 6], static_cast<int>(sl % 6));
      const std::uint32_t root = find_root(joins.side_up, x);
      joins.side_up[x] = root;  // straight to its root: the next round's find is short
      std::uint32_t& id = layer_id[r.slot_of(root / 6, static_cast<int>(root % 6))];
      if (id == kOut) id = static_cast<std::uint32_t>(r.layers++);
      r.layer[sl] = id;
    }
  }
  Forest stacks(r.layers);
  {
    // Neighbouring hexes mostly share a group's two layers: a pair just joined is not joined
    // again (a join is idempotent).
    std::array<std::pair<std::uint32_t, std::uint32_t>, 3> last;
    last.fill({kOut, kOut});
    for (std::uint32_t u = 0; u < nu; ++u)
      for (int g = 0; g < 3; ++g) {
        const std::pair<std::uint32_t, std::uint32_t> sides{r.layer[slot(u, hex::face_of(g, 0))], r.layer[slot(u, hex::face_of(g, 1))]};
        if (sides != last[static_cast<std::size_t>(g)]) stacks.join(sides.first, sides.second);
        last[static_cast<std::size_t>(g)] = sides;
        if (piece.is_root(element(u, g))) ++r.pieces;  // one root per piece
      }
  }
  r.stack.resize(3 * std::size_t{nu});  // every element's written below
  {
    Buffer<std::uint32_t> layer_stack(r.layers);  // per layer: its stack's root
    for (std::uint32_t l = 0; l < r.layers; ++l) layer_stack[l] = stacks.find(l);
    Big<std::int32_t> stack_id(r.layers, -1);
    for (std::uint32_t u = 0; u < nu; ++u)
      for (int g = 0; g < 3; ++g) {
        std::int32_t& id = stack_id[layer_stack[r.layer[slot(u, hex::face_of(g, 0))]]];
        if (id < 0) id = static_cast<std::int32_t>(r.stacks++);
        r.stack[element(u, g)] = id;
      }
  }

  // A piece that crosses no border face of U inside the domain ends nowhere but on the
  // domain boundary (or closes on itself): it needs no row, so its elements are no
  // constraint (U the whole mesh: uniform refinement, whatever its sheets).
  Big<char> reaches(3 * std::size_t{nu}, 0);  // per piece root
  Big<std::uint32_t> border_faces(r.layers, 0);
  for (std::uint32_t u = 0; u < nu; ++u)
    for (int f = 0; f < hex::kFaces; ++f) {
      const HexId n = mesh.neighbour(HexId(r.hexes[u]), f);
      if (!n.is_valid() || U[n.idx()]) continue;
      ++border_faces[r.layer[slot(u, f)]];
      for (int g = 0; g < 3; ++g)
        if (hex::face_axis(f) != g) reaches[piece.find(element(u, g))] = 1;  // faces holding g's edges
    }
  // The pairing graph: layers, one "on" vertex (index r.layers), an edge per element of a
  // piece that reaches the border; every layer with a border face of U inside the domain
  // joined to the on vertex (it is off). Its edges in the order the graph takes them.
  const auto on_vertex = static_cast<std::uint32_t>(r.layers);
  Big<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(3 * std::size_t{nu} + r.layers);
  for (std::uint32_t u = 0; u < nu; ++u)
    for (int g = 0; g < 3; ++g)
      if (reaches[piece.find(element(u, g))]) edges.emplace_back(r.layer[slot(u, hex::face_of(g, 0))], r.layer[slot(u, hex::face_of(g, 1))]);
  for (std::uint32_t l = 0; l < r.layers; ++l)
    if (border_faces[l]) edges.emplace_back(l, on_vertex);
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
  auto graph_of_edges = [&] {
    Graph graph(r.layers + 1);
    for (const auto& [a, b] : edges) boost::add_edge(a, b, graph);
    return graph;
  };
  if (count_conflicts) {
    r.conflicts = colouring_conflicts(graph_of_edges(), on_vertex);
    return r;
  }
  // The 2-colouring boost::is_bipartite would give (each component's least vertex white,
  // the others by parity), found by a parity union-find.
  ParityForest colouring(r.layers + 1);
  bool bipartite = true;
  for (const auto& [a, b] : edges)
    if (!colouring.join_apart(a, b)) {
      bipartite = false;
      break;
    }
  if (!bipartite) {
    const Graph graph = graph_of_edges();
    // An odd cycle: its stack cannot pair. Closure adds the hexes across the border faces of
    // the stack's smallest border layer (a grid box's one extra layer on one end).
    std::vector<std::size_t> cycle;
    boost::find_odd_cycle(graph, boost::get(boost::vertex_index, graph), std::back_inserter(cycle));
    std::uint32_t odd_root = std::numeric_limits<std::uint32_t>::max();
    for (std::size_t v : cycle)
      if (v != on_vertex) {
        odd_root = stacks.find(static_cast<std::uint32_t>(v));
        break;
      }
    // The cycle through the on vertex joins two border layers by an even path (an odd
    // count of pieces between two ends that must both be off): one end grows by the hexes
    // across it. Of the two, the one nearer the domain boundary along the chords through
    // it (the farthest of its faces' chords; an end there is free), then the smaller. A
    // cycle inside the stack: its border layer chosen so.
    Big<std::uint32_t> near(r.layers, 0);
    for (std::uint32_t u = 0; u < nu; ++u) {
      const std::uint32_t h = r.hexes[u];
      for (int f = 0; f < hex::kFaces; ++f) {
        const HexId n = mesh.neighbour(HexId(h), f);
        if (!n.is_valid() || U[n.idx()]) continue;
        const std::uint32_t l = r.layer[slot(u, f)];
        const int entry = local_face(mesh, n.idx(), mesh.face(HexId(h), f));
        near[l] = std::max(near[l], chord_to_boundary(mesh, n.idx(), entry, 1024));
      }
    }
    // Candidates: the cycle's two ends, then the stack's other border layers, each set in
    // that order by (chord distance, size); closure tries them in turn (DualProblem).
    auto before = [&](std::uint32_t x, std::uint32_t y) {
      return near[x] != near[y] ? near[x] < near[y] : border_faces[x] != border_faces[y] ? border_faces[x] < border_faces[y] : x < y;
    };
    Big<std::uint32_t> ends, others;
    for (std::size_t i = 0; i < cycle.size(); ++i) {
      if (cycle[i] != on_vertex) continue;
      for (std::size_t j : {(i + 1) % cycle.size(), (i + cycle.size() - 1) % cycle.size()})
        if (cycle[j] != on_vertex) ends.push_back(static_cast<std::uint32_t>(cycle[j]));
    }
    for (std::uint32_t l = 0; l < r.layers; ++l)
      if (border_faces[l] && stacks.find(l) == odd_root && std::find(ends.begin(), ends.end(), l) == ends.end())
        others.push_back(l);
    std::sort(ends.begin(), ends.end(), before);
    std::sort(others.begin(), others.end(), before);
    ends.insert(ends.end(), others.begin(), others.end());
    if (ends.size() > kPairingCandidates) ends.resize(kPairingCandidates);
    Big<std::int32_t> rank_of(r.layers, -1);
    for (std::size_t i = 0; i < ends.size(); ++i) rank_of[ends[i]] = static_cast<std::int32_t>(i);
    DualProblem p;
    p.rule = PlanRule::Pairing;
    p.alternatives.resize(ends.size() > 1 ? ends.size() - 1 : 0);
    std::uint32_t some_hex = 0;
    bool found = false;
    for (std::uint32_t u = 0; u < nu; ++u) {
      const std::uint32_t h = r.hexes[u];
      for (int f = 0; f < hex::kFaces; ++f) {
        const std::int32_t k = rank_of[r.layer[slot(u, f)]];
        if (k < 0) continue;
        const HexId n = mesh.neighbour(HexId(h), f);
        if (n.is_valid() && !U[n.idx()]) (k == 0 ? p.grow : p.alternatives[static_cast<std::size_t>(k - 1)]).push_back(n.idx());
        if (!found && k == 0) {
          some_hex = h;
          found = true;
        }
      }
    }
    const bool no_end = ends.empty();
    if (!found)
      for (std::uint32_t u = 0; u < nu && !found; ++u)
        for (int g = 0; g < 3 && !found; ++g)
          if (stacks.find(r.layer[slot(u, hex::face_of(g, 0))]) == odd_root) {
            some_hex = r.hexes[u];
            found = true;
          }
    for (auto& alt : p.alternatives) {
      std::sort(alt.begin(), alt.end());
      alt.erase(std::unique(alt.begin(), alt.end()), alt.end());
    }
    std::sort(p.grow.begin(), p.grow.end());
    p.grow.erase(std::unique(p.grow.begin(), p.grow.end()), p.grow.end());
    p.hex = some_hex;
    p.where = "hex " + std::to_string(some_hex);
    p.detail = no_end
                   ? "the new sheet pieces through it cannot pair: an odd cycle of side layers with no end on U's border"
                   : "an odd number of new sheet pieces between ends of the region inside the domain: an odd cycle in the "
                     "pairing graph";
    r.problems.push_back(std::move(p));
    return r;
  }
  r.on.resize(6 * std::size_t{nu});  // every slot's written below
  {
    Big<char> colour(r.layers + 1);
    for (std::uint32_t v = 0; v <= r.layers; ++v) colour[v] = colouring.find(v).second;
    const char on_colour = colour[on_vertex];
    for (std::uint32_t sl = 0; sl < 6 * nu; ++sl) r.on[sl] = colour[r.layer[sl]] == on_colour ? 1 : 0;
  }
  // U's border (the order-independent part of marking U's surface), kept with the joins.
  update_border(mesh, joins);
  r.outside_at_edge = joins.outside_at_edge;
  r.outside_at_vertex = joins.outside_at_vertex;
  r.border_hexes = joins.border_hexes;
  // Classes: pieces joined across on layers.
  Big<std::uint32_t> rep(r.layers, kOut);
  for (std::uint32_t u = 0; u < nu; ++u)
    for (int g = 0; g < 3; ++g)
      for (int t = 0; t < 2; ++t) {
        if (!r.on[slot(u, hex::face_of(g, t))]) continue;
        std::uint32_t& first = rep[r.layer[slot(u, hex::face_of(g, t))]];
        if (first == kOut) first = element(u, g);
        else piece.join(element(u, g), first);
      }
  r.cls.resize(3 * std::size_t{nu});  // every element's written below
  {
    Big<std::int32_t> class_id(3 * std::size_t{nu}, -1);
    for (std::uint32_t e = 0; e < 3 * nu; ++e) {
      std::int32_t& id = class_id[piece.find(e)];
      if (id < 0) {
        id = static_cast<std::int32_t>(r.class_stack.size());
        r.class_stack.push_back(r.stack[e]);
      }
      r.cls[e] = id;
    }
  }
  return r;
}

/// A hex of the first transition layer that a later class passes: its group g's 4 edges
/// split, and which of its two sides is on.
struct Slab {
  std::uint32_t hex = 0;
  std::int32_t cls = -1;  // its class (Reading::cls)
  int group = 0;
  std::array<char, 2> on{0, 0};
};

constexpr std::int32_t kNone = -1, kShared = -2;
constexpr const char* kRowTwice = "the pieces of one row cross this border face twice";

/// The problem of a mask no template fills (validate_masks).
DualProblem unfilled_mask(std::uint32_t h, EdgeMask m) {
  return {PlanRule::Template, {h}, "hex " + std::to_string(h),
          "split mask " + templates::to_bits(templates::SplitPattern(m)) + " is filled by no library template", h, {}};
}

/// The mesh-wide arrays mark_order needs, kept in the sheet joins (SheetJoins::slab_of ...)
/// across orders and closure rounds and left as found after each order (only the entries an
/// order touched are reset): an order costs the region and its neighbourhood, not the mesh.
struct Scratch {
  Scratch(const HexMesh& mesh, SheetJoins& joins)
      : slab_of(joins.slab_of), owner(joins.owner), vstamp(joins.vstamp), hstamp(joins.hstamp), stamp(joins.stamp) {
    if (slab_of.size() != mesh.n_hexes()) slab_of.assign(mesh.n_hexes(), -1);
    if (owner.size() != mesh.n_edges()) owner.assign(mesh.n_edges(), kNone);
    // Stamps are never reused: fresh ones (and a restart when they could wrap around).
    if (vstamp.size() != mesh.n_vertices() || hstamp.size() != mesh.n_hexes() ||
        stamp > std::numeric_limits<std::uint32_t>::max() / 2) {
      vstamp.assign(mesh.n_vertices(), 0);
      hstamp.assign(mesh.n_hexes(), 0);
      stamp = 0;
    }
  }
  Big<std::int32_t>& slab_of;  // per hex: its index in the order's slabs, -1 none
  Big<std::int32_t>& owner;    // per edge: the class splitting it, kNone, kShared
  Big<std::uint32_t>& vstamp;  // per vertex: a stamp (next_stamp)
  Big<std::uint32_t>& hstamp;  // per hex: a stamp
  std::uint32_t& stamp;
  std::uint32_t next_stamp() { return ++stamp; }
};

/// The masks for one order (rank per class). With `first_problem`, stops at the first
/// problem found (the plan then holds it alone, and no masks): the caller only wants a
/// sound plan from this order.
DualPlan mark_order(const HexMesh& mesh, std::span<const char> U, const Reading& r, const std::vector<int>& rank,
                    Scratch& scratch, bool first_problem) {
  const auto nh = static_cast<std::uint32_t>(mesh.n_hexes());
  DualPlan plan;
  plan.pieces = r.pieces;
  plan.side_layers = r.layers;
  plan.stacks = r.stacks;
  plan.classes = r.class_stack.size();
  // The transition is per class (Reading::cls): its slabs, rows and U-turns.
  auto class_of = [&](std::uint32_t h, int g) { return r.cls[r.element_of(h, g)]; };
  auto on_of = [&](std::uint32_t h, int f) { return r.on[r.slot_of(h, f)]; };
  std::vector<Slab> slabs;
  Big<std::int32_t>& slab_of = scratch.slab_of;
  Big<std::int32_t>& owner = scratch.owner;
  Big<std::uint32_t> marked_edges;  // the edges owner holds, to reset it
  // Leaves the scratch as found (every return goes through it).
  auto finish = [&](DualPlan& done) -> DualPlan {
    for (const Slab& sl : slabs) slab_of[sl.hex] = -1;
    for (std::uint32_t e : marked_edges) owner[e] = kNone;
    return std::move(done);
  };
  Big<std::uint32_t> slab_clash;
  auto add_slab = [&](std::uint32_t x, std::int32_t s, int g, std::array<char, 2> on) {
    if (slab_of[x] < 0) {
      slab_of[x] = static_cast<std::int32_t>(slabs.size());
      slabs.push_back({x, s, g, on});
      return;
    }
    const Slab& it = slabs[static_cast<std::size_t>(slab_of[x])];
    if (it.cls != s || it.group != g || it.on != on) slab_clash.push_back(x);
  };
  // Slabs: across each border face, the later of the two classes crossing it.
  for (const std::uint32_t h : r.border_hexes) {
    for (int f = 0; f < hex::kFaces; ++f) {
      const HexId n = mesh.neighbour(HexId(h), f);
      if (!n.is_valid() || U[n.idx()]) continue;
      const int a = hex::face_axis(f), p = (a + 1) % 3, q = (a + 2) % 3;
      if (class_of(h, p) == class_of(h, q)) {
        plan.problems.push_back({PlanRule::TwoFamilies, {n.idx()}, "hex " + std::to_string(h) + ", local face " + std::to_string(f),
                                 kRowTwice, h, {}});
        if (first_problem) return finish(plan);
        continue;
      }
      const int late = rank[static_cast<std::size_t>(class_of(h, p))] > rank[static_cast<std::size_t>(class_of(h, q))] ? p : q;
      const int le = edge_on_faces(late, f, f);
      const EdgeId e = mesh.edge(HexId(h), le);
      const int nle = local_edge(mesh, n.idx(), e);
      const int ng = hex::edge_axis(nle);
      // Side t of (h, late) holds the border edge oe of the third axis, whose two ends are on
      // one side of (n, ng) (oe is not of n's axis ng): either end tells which.
      std::array<char, 2> on{0, 0};
      const int other = 3 - a - late;
      const HexCell& cell = mesh.cell(HexId(h));
      for (int t = 0; t < 2; ++t) {
        const int oe = edge_on_faces(other, f, hex::face_of(late, t));
        const std::uint32_t end = cell[static_cast<std::size_t>(hex::kEdgeCorners[static_cast<std::size_t>(oe)][0])];
        const int ns = side_holding(mesh, n.idx(), ng, end);
        on[static_cast<std::size_t>(ns)] = on_of(h, hex::face_of(late, t));
      }
      add_slab(n.idx(), class_of(h, late), ng, on);
    }
    // The edge cells: around a border edge of h whose two faces the edge's class passes.
    for (int le = 0; le < hex::kEdges; ++le) {
      const int c = hex::edge_axis(le);
      const auto& ef = hex::kEdgeFaces[static_cast<std::size_t>(le)];
      const HexId n1 = mesh.neighbour(HexId(h), ef[0]), n2 = mesh.neighbour(HexId(h), ef[1]);
      if (!n1.is_valid() || !n2.is_valid() || U[n1.idx()] || U[n2.idx()]) continue;
      const std::int32_t s = class_of(h, c);
      bool late_both = true;
      for (int k = 0; k < 2; ++k) {
        const int other = 3 - hex::face_axis(ef[static_cast<std::size_t>(k)]) - c;
        if (rank[static_cast<std::size_t>(s)] <= rank[static_cast<std::size_t>(class_of(h, other))]) late_both = false;
      }
      if (!late_both) continue;
      const EdgeId e = mesh.edge(HexId(h), le);
      const auto ev = mesh.edge_vertices(e);
      const int s0 = side_holding(mesh, h, c, ev[0].idx());
      for (std::uint32_t x : mesh.vertex_hexes(ev[0])) {
        if (U[x] || x == n1.idx() || x == n2.idx()) continue;
        const int xle = local_edge(mesh, x, e);
        if (xle < 0) continue;
        const int xg = hex::edge_axis(xle);
        std::array<char, 2> on{0, 0};
        for (int t = 0; t < 2; ++t) {
          const int hs = t == 0 ? s0 : 1 - s0;  // side of (h, c) holding ev[t]
          on[static_cast<std::size_t>(side_holding(mesh, x, xg, ev[static_cast<std::size_t>(t)].idx()))] =
              on_of(h, hex::face_of(c, hs));
        }
        add_slab(x, s, xg, on);
      }
    }
  }
  for (std::uint32_t x : slab_clash)
    plan.problems.push_back({PlanRule::TwoFamilies, {x}, "hex " + std::to_string(x),
                             "two classes of new sheet pieces (or one, two ways) pass it in the first transition layer", x, {}});
  if (first_problem && !plan.problems.empty()) return finish(plan);
  plan.slab_hexes = slabs.size();

  Big<std::uint32_t> shared_edges;
  // Local edge le of hex h split by class s; a newly split edge's ends kept for the masks.
  Big<std::uint32_t> marked_ends;
  auto mark = [&](std::uint32_t h, int le, std::int32_t s) {
    const EdgeId e = mesh.edge(HexId(h), le);
    std::int32_t& o = owner[e.idx()];
    if (o == kNone) {
      o = s;
      marked_edges.push_back(e.idx());
      const HexCell& cell = mesh.cell(HexId(h));
      for (const int k : hex::kEdgeCorners[static_cast<std::size_t>(le)]) marked_ends.push_back(cell[static_cast<std::size_t>(k)]);
    } else if (o != s && o != kShared) {
      o = kShared;
      shared_edges.push_back(e.idx());
    }
  };
  // U's edges that an outside hex has.
  for (const std::uint32_t h : r.border_hexes)
    for (int le = 0; le < hex::kEdges; ++le) {
      if (r.outside_at_edge[mesh.edge(HexId(h), le).idx()] != 0) mark(h, le, class_of(h, hex::edge_axis(le)));
    }
  for (const Slab& sl : slabs)
    for (int q = 0; q < 4; ++q) mark(sl.hex, 4 * sl.group + q, sl.cls);

  // Rows and U-turns, class by class.
  auto in_region = [&](std::uint32_t x, std::int32_t s) {
    if (U[x]) return true;
    const std::int32_t k = slab_of[x];
    return k >= 0 && slabs[static_cast<std::size_t>(k)].cls == s;
  };
  // Candidates: the nodes of on sides; of U's, only those a hex outside U has (every hex
  // around any other is in U, so in the region of every class): only border hexes have
  // them, read in U's order as before.
  std::vector<Big<std::uint32_t>> candidates(r.class_stack.size());
  for (const std::uint32_t h : r.border_hexes) {
    const std::uint32_t u = r.index[h];
    const HexCell& cell = mesh.cell(HexId(h));
    for (int g = 0; g < 3; ++g)
      for (int t = 0; t < 2; ++t)
        if (r.on[slot(u, hex::face_of(g, t))])
          for (int k : hex::kFaceCorners[static_cast<std::size_t>(hex::face_of(g, t))]) {
            const std::uint32_t v = cell[static_cast<std::size_t>(k)];
            if (r.outside_at_vertex[v] != 0) candidates[static_cast<std::size_t>(r.cls[element(u, g)])].push_back(v);
          }
  }
  for (const Slab& sl : slabs)
    for (int t = 0; t < 2; ++t)
      if (sl.on[static_cast<std::size_t>(t)])
        for (int k : hex::kFaceCorners[static_cast<std::size_t>(hex::face_of(sl.group, t))])
          candidates[static_cast<std::size_t>(sl.cls)].push_back(mesh.vertex(HexId(sl.hex), k).idx());
  Big<std::uint32_t>& vstamp = scratch.vstamp;
  Big<std::uint32_t>& hstamp = scratch.hstamp;
  Big<std::uint32_t> rows;
  for (std::size_t si = 0; si < r.class_stack.size(); ++si) {
    const auto s = static_cast<std::int32_t>(si);
    // The class's row nodes, each once, in increasing order (the order marks are made in).
    const std::uint32_t seen_vertex = scratch.next_stamp();
    rows.clear();
    for (std::uint32_t v : candidates[si]) {
      if (vstamp[v] == seen_vertex) continue;
      vstamp[v] = seen_vertex;
      for (std::uint32_t x : mesh.vertex_hexes(VertexId(v)))
        if (!in_region(x, s)) {
          rows.push_back(v);
          break;
        }
    }
    Big<std::uint32_t>().swap(candidates[si]);
    std::sort(rows.begin(), rows.end());
    const std::uint32_t row = scratch.next_stamp();
    for (std::uint32_t v : rows) vstamp[v] = row;
    plan.row_nodes += rows.size();
    const std::uint32_t seen = scratch.next_stamp();
    for (std::uint32_t v : rows)
      for (std::uint32_t x : mesh.vertex_hexes(VertexId(v))) {
        if (hstamp[x] == seen || in_region(x, s)) continue;
        hstamp[x] = seen;
        const HexCell& cell = mesh.cell(HexId(x));
        for (int le = 0; le < hex::kEdges; ++le) {
          const bool r0 = vstamp[cell[static_cast<std::size_t>(hex::kEdgeCorners[static_cast<std::size_t>(le)][0])]] == row;
          const bool r1 = vstamp[cell[static_cast<std::size_t>(hex::kEdgeCorners[static_cast<std::size_t>(le)][1])]] == row;
          if (r0 != r1) mark(x, le, s);
        }
      }
  }
  if (first_problem && !shared_edges.empty()) {
    plan.problems.push_back({PlanRule::TwoFamilies, {}, "edge " + std::to_string(shared_edges.front()),
                             "split by two classes of new sheet pieces", 0, {}});
    return finish(plan);
  }
  std::sort(shared_edges.begin(), shared_edges.end());  // named in edge order
  for (std::uint32_t e : shared_edges) {
    DualProblem p{PlanRule::TwoFamilies, {}, "edge " + std::to_string(e), "split by two classes of new sheet pieces", 0, {}};
    const auto ev = mesh.edge_vertices(EdgeId(e));
    bool first = true;
    for (std::uint32_t x : mesh.vertex_hexes(ev[0]))
      if (local_edge(mesh, x, EdgeId(e)) >= 0) {
        if (first) p.hex = x;
        first = false;
        if (!U[x]) p.grow.push_back(x);
      }
    p.where += " (vertices " + std::to_string(ev[0].idx()) + "-" + std::to_string(ev[1].idx()) + ")";
    plan.problems.push_back(std::move(p));
  }

  // Masks: U's hexes split everything; a hex outside U has a split edge only when it holds
  // an end of one, so only the hexes around those ends are read.
  const auto& table = refinement_table();
  plan.mask.assign(nh, 0);
  for (const std::uint32_t h : r.hexes) plan.mask[h] = kAllEdges;
  Big<std::uint32_t> touched;
  {
    const std::uint32_t seen_vertex = scratch.next_stamp(), seen_hex = scratch.next_stamp();
    for (const std::uint32_t v : marked_ends) {
      if (vstamp[v] == seen_vertex) continue;
      vstamp[v] = seen_vertex;
      for (std::uint32_t x : mesh.vertex_hexes(VertexId(v)))
        if (!U[x] && hstamp[x] != seen_hex) {
          hstamp[x] = seen_hex;
          touched.push_back(x);
        }
    }
  }
  std::sort(touched.begin(), touched.end());
  std::size_t changed_outside = 0, outside_hexes = 0;
  for (std::uint32_t h : touched) {
    EdgeMask m = 0;
    for (int le = 0; le < hex::kEdges; ++le)
      if (owner[mesh.edge(HexId(h), le).idx()] != kNone) m = static_cast<EdgeMask>(m | (1u << le));
    plan.mask[h] = m;
    if (m == 0) continue;
    ++changed_outside;
    const templates::Placement* p = table.find(m);
    if (p) {
      outside_hexes += p->hexes.size();
    } else {
      plan.problems.push_back(unfilled_mask(h, m));
      if (first_problem) return finish(plan);
    }
  }
  // Every hex: its template's hex count, 1 unchanged (0 for a mask no template fills).
  plan.output_hexes = r.hexes.size() * table.find(kAllEdges)->hexes.size() + outside_hexes +
                      (nh - r.hexes.size() - changed_outside);
  return finish(plan);
}

}  // namespace

std::vector<DualProblem> validate_masks(std::span<const EdgeMask> mask) {
  std::vector<DualProblem> out;
  const auto& table = refinement_table();
  for (std::uint32_t h = 0; h < mask.size(); ++h)
    if (mask[h] != 0 && !table.find(mask[h])) out.push_back(unfilled_mask(h, mask[h]));
  return out;
}

SheetJoins::SheetJoins(const HexMesh& mesh) : side_up(6 * mesh.n_hexes()), piece_up(3 * mesh.n_hexes()), joined(mesh.n_hexes(), 0) {
  if (6 * mesh.n_hexes() > std::numeric_limits<std::uint32_t>::max())
    throw Error("plan_dual: " + std::to_string(mesh.n_hexes()) + " hexes are more than 32-bit face slots hold");
  std::iota(side_up.begin(), side_up.end(), std::uint32_t{0});
  std::iota(piece_up.begin(), piece_up.end(), std::uint32_t{0});
}

void SheetJoins::clear() {
  // Only the joined hexes' slots and elements were ever joined.
  for (const std::uint32_t h : joined_hexes) {
    for (std::uint32_t k = 6 * h; k < 6 * h + 6; ++k) side_up[k] = k;
    for (std::uint32_t k = 3 * h; k < 3 * h + 3; ++k) piece_up[k] = k;
    joined[h] = 0;
  }
  joined_hexes.clear();
  counts_made = false;  // the border is counted afresh too
}

bool pairs(const HexMesh& mesh, std::span<const char> U) {
  SheetJoins joins(mesh);
  return read_sheets(mesh, U, joins).problems.empty();
}

std::size_t pairing_conflicts(const HexMesh& mesh, std::span<const char> U) {
  SheetJoins joins(mesh);
  return read_sheets(mesh, U, joins, true).conflicts;
}

namespace {

/// The hull's worklist from `todo` (hexes that may meet U in two faces): every hex that
/// meets U in two or more faces joins, and its neighbours are read again. Returns the
/// hexes added.
std::size_t close_notches(const HexMesh& mesh, std::span<char> U, std::vector<std::uint32_t> todo) {
  std::size_t added = 0;
  auto faces_on_u = [&](std::uint32_t x) {
    int k = 0;
    for (int f = 0; f < hex::kFaces; ++f) {
      const HexId n = mesh.neighbour(HexId(x), f);
      k += n.is_valid() && U[n.idx()] ? 1 : 0;
    }
    return k;
  };
  // A worklist: a hex that joins can only raise its neighbours' counts.
  std::vector<std::uint32_t> next;
  while (!todo.empty()) {
    next.clear();
    for (std::uint32_t x : todo) {
      if (U[x] || faces_on_u(x) < 2) continue;
      U[x] = 1;
      ++added;
      for (int f = 0; f < hex::kFaces; ++f) {
        const HexId n = mesh.neighbour(HexId(x), f);
        if (n.is_valid() && !U[n.idx()]) next.push_back(n.idx());
      }
    }
    std::swap(todo, next);
  }
  return added;
}

/// The hexes outside U next to the hexes `from` (each of U), with repeats.
std::vector<std::uint32_t> outside_next_to(const HexMesh& mesh, std::span<const char> U, auto&& from) {
  std::vector<std::uint32_t> out;
  for (const std::uint32_t h : from)
    for (int f = 0; f < hex::kFaces; ++f) {
      const HexId n = mesh.neighbour(HexId(h), f);
      if (n.is_valid() && !U[n.idx()]) out.push_back(n.idx());
    }
  return out;
}

}  // namespace

std::size_t fill_notches(const HexMesh& mesh, std::span<char> U) {
  if (U.size() != mesh.n_hexes()) throw Error("fill_notches: the region is for another mesh");
  // Only a hex next to U can meet it in two faces: the worklist starts there (the result,
  // the least set closed under the rule, does not depend on the order).
  std::vector<std::uint32_t> in_u;
  for (std::uint32_t h = 0; h < U.size(); ++h)
    if (U[h]) in_u.push_back(h);
  return close_notches(mesh, U, outside_next_to(mesh, U, in_u));
}

std::size_t fill_notches(const HexMesh& mesh, std::span<char> U, std::span<const std::uint32_t> entered) {
  if (U.size() != mesh.n_hexes()) throw Error("fill_notches: the region is for another mesh");
  for (const std::uint32_t h : entered)
    if (h >= U.size() || !U[h]) throw Error("fill_notches: an entered hex " + std::to_string(h) + " is not in the region");
  // U without `entered` was closed: a hex that meets U in two faces now is next to one of them.
  return close_notches(mesh, U, outside_next_to(mesh, U, entered));
}

DualPlan plan_dual(const HexMesh& mesh, std::span<const char> U, const StackRank& rank, SheetJoins* joins) {
  if (U.size() != mesh.n_hexes()) throw Error("plan_dual: the region is for another mesh");
  std::optional<SheetJoins> own;
  if (!joins) joins = &own.emplace(mesh);
  Reading r = read_sheets(mesh, U, *joins);
  if (!r.problems.empty()) {
    DualPlan plan;
    plan.pieces = r.pieces;
    plan.side_layers = r.layers;
    plan.stacks = r.stacks;
    plan.problems = std::move(r.problems);
    return plan;
  }
  // Ranks per class: given, else by the stacks' order (every order of at most 3 stacks,
  // else discovery order and its reverse), classes of one stack by discovery.
  const std::size_t nc = r.class_stack.size();
  std::vector<std::vector<int>> orders;
  if (rank) {
    std::vector<int> ranks(nc, 0);
    std::vector<char> set(nc, 0);
    for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
      if (U[h])
        for (int g = 0; g < 3; ++g) {
          const auto c = static_cast<std::size_t>(r.cls[r.element_of(h, g)]);
          if (!set[c]) ranks[c] = rank(h, g);
          set[c] = 1;
        }
    orders.push_back(std::move(ranks));
  } else {
    std::vector<int> perm(r.stacks);
    std::iota(perm.begin(), perm.end(), 0);
    std::vector<std::vector<int>> stack_orders;
    if (r.stacks <= 3) {
      do stack_orders.push_back(perm);
      while (std::next_permutation(perm.begin(), perm.end()));
    } else {
      stack_orders.push_back(perm);
      std::reverse(perm.begin(), perm.end());
      stack_orders.push_back(perm);
    }
    for (const auto& so : stack_orders) {
      std::vector<int> ranks(nc);
      for (std::size_t c = 0; c < nc; ++c)
        ranks[c] = so[static_cast<std::size_t>(r.class_stack[c])] * static_cast<int>(nc) + static_cast<int>(c);
      orders.push_back(std::move(ranks));
    }
  }
  // The first order is planned in full (its problems are closure's when no order is
  // sound); the others only to find a sound plan, so each stops at its first problem. A
  // class crossing a border face twice does not depend on the order: then none is sound.
  Scratch scratch(mesh, *joins);
  DualPlan best;
  bool have = false;
  for (const auto& ranks : orders) {
    DualPlan p = mark_order(mesh, U, r, ranks, scratch, have);
    const bool better = !have || (best.problems.empty() ? p.problems.empty() && p.output_hexes < best.output_hexes
                                                       : p.problems.empty());
    if (better) {
      best = std::move(p);
      have = true;
    }
    if (std::any_of(best.problems.begin(), best.problems.end(), [](const DualProblem& q) {
          return q.detail == kRowTwice;
        }))
      break;
  }
  return best;
}

}  // namespace hexdual::refine::impl
