// The 2-refinement rule on the mesh's own sheets (dual_plan.hpp).
#include "dual_plan.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <unordered_map>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/bipartite.hpp>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"

namespace hexdual::refine::impl {

namespace {

/// Union-find with path halving.
class Forest {
 public:
  explicit Forest(std::size_t n) : up_(n) { std::iota(up_.begin(), up_.end(), std::uint32_t{0}); }
  std::uint32_t find(std::uint32_t x) {
    while (up_[x] != x) {
      up_[x] = up_[up_[x]];
      x = up_[x];
    }
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) up_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::uint32_t> up_;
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
int edge_on_faces(int axis, int f1, int f2) {
  for (int q = 0; q < 4; ++q) {
    const int le = 4 * axis + q;
    const auto& ef = hex::kEdgeFaces[static_cast<std::size_t>(le)];
    if ((ef[0] == f1 || ef[1] == f1) && (ef[0] == f2 || ef[1] == f2)) return le;
  }
  return -1;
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

/// The order-independent part: pieces, side layers, stacks, the colouring.
struct Reading {
  std::vector<std::uint32_t> layer;     // per slot of a U hex: its side layer (root); others unused
  std::vector<std::int32_t> stack;      // per element of a U hex: its stack (dense id)
  std::vector<char> on;                 // per slot of a U hex: its side layer is on (a row)
  std::size_t pieces = 0, layers = 0, stacks = 0;
  /// Per element of a U hex: its class (dense id), the pieces joined across on layers: a
  /// row's two pieces, which U-turn together and so pass the transition alike. The order
  /// ranks classes (on a grid box a class is two neighbouring pieces of one family).
  std::vector<std::int32_t> cls;
  std::vector<std::int32_t> class_stack;  ///< per class: its stack
  std::vector<char> outside_edge;  ///< per mesh edge: a hex outside U has it
  std::vector<DualProblem> problems;    // pairing
  /// With count_conflicts: the elements a breadth-first 2-colouring of the pairing graph
  /// (from the on vertex, then each other component) leaves with both sides alike (0 exactly
  /// when it pairs): how far from pairing, for closure to compare growths.
  std::size_t conflicts = 0;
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

Reading read_sheets(const HexMesh& mesh, std::span<const char> U, bool count_conflicts = false) {
  const auto nh = static_cast<std::uint32_t>(mesh.n_hexes());
  Reading r;
  Forest sides(6 * std::size_t{nh}), piece(3 * std::size_t{nh});
  for (std::uint32_t h = 0; h < nh; ++h) {
    if (!U[h]) continue;
    for (int f = 0; f < hex::kFaces; ++f) {
      const HexId n = mesh.neighbour(HexId(h), f);
      if (!n.is_valid() || !U[n.idx()] || n.idx() < h) continue;
      const int nf = local_face(mesh, n.idx(), mesh.face(HexId(h), f));
      sides.join(slot(h, f), slot(n.idx(), nf));
    }
    for (int g = 0; g < 3; ++g)
      for (int a = 0; a < 3; ++a) {
        if (a == g) continue;
        const int b = 3 - g - a;
        for (int s = 0; s < 2; ++s) {
          const int F = hex::face_of(a, s);
          const HexId n = mesh.neighbour(HexId(h), F);
          if (!n.is_valid() || !U[n.idx()] || n.idx() < h) continue;
          // The group of n holding g's edges on F, and the sides holding F's other edges.
          const int ge = edge_on_faces(g, F, F);
          const int nge = local_edge(mesh, n.idx(), mesh.edge(HexId(h), ge));
          const int ng = hex::edge_axis(nge);
          piece.join(element(h, g), element(n.idx(), ng));
          for (int t = 0; t < 2; ++t) {
            const int le = edge_on_faces(b, F, hex::face_of(g, t));
            const int nle = local_edge(mesh, n.idx(), mesh.edge(HexId(h), le));
            const auto& nef = hex::kEdgeFaces[static_cast<std::size_t>(nle)];
            const int nside = hex::face_axis(nef[0]) == ng ? nef[0] : nef[1];
            sides.join(slot(h, hex::face_of(g, t)), slot(n.idx(), nside));
          }
        }
      }
  }
  // Stacks: side layers joined by elements. Dense ids for layers and stacks.
  r.layer.assign(6 * std::size_t{nh}, 0);
  std::unordered_map<std::uint32_t, std::uint32_t> layer_id;
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h])
      for (int f = 0; f < hex::kFaces; ++f) {
        const std::uint32_t root = sides.find(slot(h, f));
        const auto it = layer_id.try_emplace(root, static_cast<std::uint32_t>(layer_id.size())).first;
        r.layer[slot(h, f)] = it->second;
      }
  r.layers = layer_id.size();
  Forest stacks(r.layers);
  std::unordered_map<std::uint32_t, char> piece_roots;
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h])
      for (int g = 0; g < 3; ++g) {
        stacks.join(r.layer[slot(h, hex::face_of(g, 0))], r.layer[slot(h, hex::face_of(g, 1))]);
        piece_roots.emplace(piece.find(element(h, g)), 1);
      }
  r.pieces = piece_roots.size();
  r.stack.assign(3 * std::size_t{nh}, -1);
  std::unordered_map<std::uint32_t, std::int32_t> stack_id;
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h])
      for (int g = 0; g < 3; ++g) {
        const std::uint32_t root = stacks.find(r.layer[slot(h, hex::face_of(g, 0))]);
        r.stack[element(h, g)] = stack_id.try_emplace(root, static_cast<std::int32_t>(stack_id.size())).first->second;
      }
  r.stacks = stack_id.size();

  // A piece that crosses no border face of U inside the domain ends nowhere but on the
  // domain boundary (or closes on itself): it needs no row, so its elements are no
  // constraint (U the whole mesh: uniform refinement, whatever its sheets).
  std::unordered_map<std::uint32_t, char> reaches;
  for (std::uint32_t h = 0; h < nh; ++h) {
    if (!U[h]) continue;
    for (int g = 0; g < 3; ++g)
      for (int f = 0; f < hex::kFaces; ++f) {
        if (hex::face_axis(f) == g) continue;  // faces holding g's edges
        const HexId n = mesh.neighbour(HexId(h), f);
        if (n.is_valid() && !U[n.idx()]) reaches[piece.find(element(h, g))] = 1;
      }
  }
  // The pairing graph: layers, one "on" vertex (index r.layers), an edge per element of a
  // piece that reaches the border; every layer with a border face of U inside the domain
  // joined to the on vertex (it is off).
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
  Graph graph(r.layers + 1);
  const auto on_vertex = r.layers;
  std::vector<std::uint32_t> border_faces(r.layers, 0);
  for (std::uint32_t h = 0; h < nh; ++h) {
    if (!U[h]) continue;
    for (int g = 0; g < 3; ++g)
      if (reaches.count(piece.find(element(h, g))))
        boost::add_edge(r.layer[slot(h, hex::face_of(g, 0))], r.layer[slot(h, hex::face_of(g, 1))], graph);
    for (int f = 0; f < hex::kFaces; ++f) {
      const HexId n = mesh.neighbour(HexId(h), f);
      if (n.is_valid() && !U[n.idx()]) ++border_faces[r.layer[slot(h, f)]];
    }
  }
  for (std::uint32_t l = 0; l < r.layers; ++l)
    if (border_faces[l]) boost::add_edge(l, on_vertex, graph);
  std::vector<boost::default_color_type> colour(r.layers + 1);
  auto cmap = boost::make_iterator_property_map(colour.begin(), boost::get(boost::vertex_index, graph));
  if (count_conflicts) {
    r.conflicts = colouring_conflicts(graph, on_vertex);
    return r;
  }
  if (!boost::is_bipartite(graph, boost::get(boost::vertex_index, graph), cmap)) {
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
    std::vector<std::uint32_t> near(r.layers, 0);
    for (std::uint32_t h = 0; h < nh; ++h) {
      if (!U[h]) continue;
      for (int f = 0; f < hex::kFaces; ++f) {
        const HexId n = mesh.neighbour(HexId(h), f);
        if (!n.is_valid() || U[n.idx()]) continue;
        const std::uint32_t l = r.layer[slot(h, f)];
        const int entry = local_face(mesh, n.idx(), mesh.face(HexId(h), f));
        near[l] = std::max(near[l], chord_to_boundary(mesh, n.idx(), entry, 1024));
      }
    }
    // Candidates: the cycle's two ends, then the stack's other border layers, each set in
    // that order by (chord distance, size); closure tries them in turn (DualProblem).
    auto before = [&](std::uint32_t x, std::uint32_t y) {
      return near[x] != near[y] ? near[x] < near[y] : border_faces[x] != border_faces[y] ? border_faces[x] < border_faces[y] : x < y;
    };
    std::vector<std::uint32_t> ends, others;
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
    std::vector<std::int32_t> rank_of(r.layers, -1);
    for (std::size_t i = 0; i < ends.size(); ++i) rank_of[ends[i]] = static_cast<std::int32_t>(i);
    DualProblem p;
    p.rule = PlanRule::Pairing;
    p.alternatives.resize(ends.size() > 1 ? ends.size() - 1 : 0);
    std::uint32_t some_hex = 0;
    bool found = false;
    for (std::uint32_t h = 0; h < nh; ++h) {
      if (!U[h]) continue;
      for (int f = 0; f < hex::kFaces; ++f) {
        const std::int32_t k = rank_of[r.layer[slot(h, f)]];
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
      for (std::uint32_t h = 0; h < nh && !found; ++h)
        for (int g = 0; g < 3 && !found; ++g)
          if (U[h] && stacks.find(r.layer[slot(h, hex::face_of(g, 0))]) == odd_root) {
            some_hex = h;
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
  r.on.assign(6 * std::size_t{nh}, 0);
  const auto on_colour = colour[on_vertex];
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h])
      for (int f = 0; f < hex::kFaces; ++f) r.on[slot(h, f)] = colour[r.layer[slot(h, f)]] == on_colour ? 1 : 0;
  // The edges of the hexes outside U that share a vertex with U (the order-independent
  // part of marking U's surface).
  r.outside_edge.assign(mesh.n_edges(), 0);
  {
    std::vector<char> seen(nh, 0);
    for (std::uint32_t h = 0; h < nh; ++h) {
      if (!U[h]) continue;
      for (int k = 0; k < 8; ++k)
        for (std::uint32_t x : mesh.vertex_hexes(mesh.vertex(HexId(h), k)))
          if (!U[x] && !seen[x]) {
            seen[x] = 1;
            for (int le = 0; le < hex::kEdges; ++le) r.outside_edge[mesh.edge(HexId(x), le).idx()] = 1;
          }
    }
  }
  // Classes: pieces joined across on layers.
  std::vector<std::uint32_t> rep(r.layers, std::numeric_limits<std::uint32_t>::max());
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h])
      for (int g = 0; g < 3; ++g)
        for (int t = 0; t < 2; ++t) {
          if (!r.on[slot(h, hex::face_of(g, t))]) continue;
          std::uint32_t& first = rep[r.layer[slot(h, hex::face_of(g, t))]];
          if (first == std::numeric_limits<std::uint32_t>::max()) first = element(h, g);
          else piece.join(element(h, g), first);
        }
  r.cls.assign(3 * std::size_t{nh}, -1);
  std::unordered_map<std::uint32_t, std::int32_t> class_id;
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h])
      for (int g = 0; g < 3; ++g) {
        const auto [it, fresh] = class_id.try_emplace(piece.find(element(h, g)), static_cast<std::int32_t>(class_id.size()));
        r.cls[element(h, g)] = it->second;
        if (fresh) r.class_stack.push_back(r.stack[element(h, g)]);
      }
  return r;
}

/// A hex of the first transition layer that a later class passes: its group g's 4 edges
/// split, and which of its two sides is on.
struct Slab {
  std::int32_t cls = -1;  // its class (Reading::cls)
  int group = 0;
  std::array<char, 2> on{0, 0};
};

constexpr std::int32_t kNone = -1, kShared = -2;

/// The masks for one order (rank per class).
DualPlan mark_order(const HexMesh& mesh, std::span<const char> U, const Reading& r, const std::vector<int>& rank) {
  const auto nh = static_cast<std::uint32_t>(mesh.n_hexes());
  DualPlan plan;
  plan.pieces = r.pieces;
  plan.side_layers = r.layers;
  plan.stacks = r.stacks;
  plan.classes = r.class_stack.size();
  // The transition is per class (Reading::cls): its slabs, rows and U-turns.
  auto class_of = [&](std::uint32_t h, int g) { return r.cls[element(h, g)]; };
  std::unordered_map<std::uint32_t, Slab> slabs;
  std::vector<std::uint32_t> slab_clash;
  auto add_slab = [&](std::uint32_t x, std::int32_t s, int g, std::array<char, 2> on) {
    auto [it, fresh] = slabs.try_emplace(x, Slab{s, g, on});
    if (!fresh && (it->second.cls != s || it->second.group != g || it->second.on != on)) slab_clash.push_back(x);
  };
  // Slabs: across each border face, the later of the two classes crossing it.
  for (std::uint32_t h = 0; h < nh; ++h) {
    if (!U[h]) continue;
    for (int f = 0; f < hex::kFaces; ++f) {
      const HexId n = mesh.neighbour(HexId(h), f);
      if (!n.is_valid() || U[n.idx()]) continue;
      const int a = hex::face_axis(f), p = (a + 1) % 3, q = (a + 2) % 3;
      if (class_of(h, p) == class_of(h, q)) {
        plan.problems.push_back({PlanRule::TwoFamilies, {n.idx()}, "hex " + std::to_string(h) + ", local face " + std::to_string(f),
                                 "the pieces of one row cross this border face twice", h, {}});
        continue;
      }
      const int late = rank[static_cast<std::size_t>(class_of(h, p))] > rank[static_cast<std::size_t>(class_of(h, q))] ? p : q;
      const int le = edge_on_faces(late, f, f);
      const EdgeId e = mesh.edge(HexId(h), le);
      const int nle = local_edge(mesh, n.idx(), e);
      const int ng = hex::edge_axis(nle);
      // Side t of (h, late) holds vertex v_t of a border edge of the third axis.
      std::array<char, 2> on{0, 0};
      const int other = 3 - a - late;
      for (int t = 0; t < 2; ++t) {
        const int oe = edge_on_faces(other, f, hex::face_of(late, t));
        const auto ev = mesh.edge_vertices(mesh.edge(HexId(h), oe));
        const int ns = side_holding(mesh, n.idx(), ng, ev[0].idx());
        on[static_cast<std::size_t>(ns)] = r.on[slot(h, hex::face_of(late, t))];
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
              r.on[slot(h, hex::face_of(c, hs))];
        }
        add_slab(x, s, xg, on);
      }
    }
  }
  for (std::uint32_t x : slab_clash)
    plan.problems.push_back({PlanRule::TwoFamilies, {x}, "hex " + std::to_string(x),
                             "two classes of new sheet pieces (or one, two ways) pass it in the first transition layer", x, {}});
  plan.slab_hexes = slabs.size();

  std::vector<std::int32_t> owner(mesh.n_edges(), kNone);
  std::vector<std::uint32_t> shared_edges;
  auto mark = [&](EdgeId e, std::int32_t s) {
    std::int32_t& o = owner[e.idx()];
    if (o == kNone) o = s;
    else if (o != s && o != kShared) {
      o = kShared;
      shared_edges.push_back(e.idx());
    }
  };
  // U's edges that an outside hex has.
  const std::vector<char>& outside_edge = r.outside_edge;
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h])
      for (int le = 0; le < hex::kEdges; ++le) {
        const EdgeId e = mesh.edge(HexId(h), le);
        if (outside_edge[e.idx()]) mark(e, class_of(h, hex::edge_axis(le)));
      }
  for (const auto& [x, sl] : slabs)
    for (int q = 0; q < 4; ++q) mark(mesh.edge(HexId(x), 4 * sl.group + q), sl.cls);

  // Rows and U-turns, class by class.
  auto in_region = [&](std::uint32_t x, std::int32_t s) {
    if (U[x]) return true;
    const auto it = slabs.find(x);
    return it != slabs.end() && it->second.cls == s;
  };
  std::vector<std::vector<std::uint32_t>> candidates(r.class_stack.size());
  for (std::uint32_t h = 0; h < nh; ++h)
    if (U[h])
      for (int g = 0; g < 3; ++g)
        for (int t = 0; t < 2; ++t)
          if (r.on[slot(h, hex::face_of(g, t))])
            for (int k : hex::kFaceCorners[static_cast<std::size_t>(hex::face_of(g, t))])
              candidates[static_cast<std::size_t>(class_of(h, g))].push_back(mesh.vertex(HexId(h), k).idx());
  for (const auto& [x, sl] : slabs)
    for (int t = 0; t < 2; ++t)
      if (sl.on[static_cast<std::size_t>(t)])
        for (int k : hex::kFaceCorners[static_cast<std::size_t>(hex::face_of(sl.group, t))])
          candidates[static_cast<std::size_t>(sl.cls)].push_back(mesh.vertex(HexId(x), k).idx());
  std::vector<std::uint32_t> vstamp(mesh.n_vertices(), 0), hstamp(nh, 0);
  std::uint32_t stamp = 0;
  for (std::size_t si = 0; si < r.class_stack.size(); ++si) {
    const auto s = static_cast<std::int32_t>(si);
    auto& cand = candidates[si];
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    const std::uint32_t row = ++stamp;
    std::vector<std::uint32_t> rows;
    for (std::uint32_t v : cand) {
      bool boundary = false;
      for (std::uint32_t x : mesh.vertex_hexes(VertexId(v)))
        if (!in_region(x, s)) boundary = true;
      if (!boundary) continue;
      vstamp[v] = row;
      rows.push_back(v);
    }
    plan.row_nodes += rows.size();
    const std::uint32_t seen = ++stamp;
    for (std::uint32_t v : rows)
      for (std::uint32_t x : mesh.vertex_hexes(VertexId(v))) {
        if (hstamp[x] == seen || in_region(x, s)) continue;
        hstamp[x] = seen;
        const HexCell& cell = mesh.cell(HexId(x));
        for (int le = 0; le < hex::kEdges; ++le) {
          const bool r0 = vstamp[cell[static_cast<std::size_t>(hex::kEdgeCorners[static_cast<std::size_t>(le)][0])]] == row;
          const bool r1 = vstamp[cell[static_cast<std::size_t>(hex::kEdgeCorners[static_cast<std::size_t>(le)][1])]] == row;
          if (r0 != r1) mark(mesh.edge(HexId(x), le), s);
        }
      }
  }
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

  // Masks.
  plan.mask.assign(nh, 0);
  for (std::uint32_t h = 0; h < nh; ++h) {
    if (U[h]) {
      plan.mask[h] = kAllEdges;
      continue;
    }
    EdgeMask m = 0;
    for (int le = 0; le < hex::kEdges; ++le)
      if (owner[mesh.edge(HexId(h), le).idx()] != kNone) m = static_cast<EdgeMask>(m | (1u << le));
    plan.mask[h] = m;
  }
  std::vector<DualProblem> unfilled = validate_masks(plan.mask);
  plan.problems.insert(plan.problems.end(), unfilled.begin(), unfilled.end());
  const auto& table = refinement_table();
  for (EdgeMask m : plan.mask) {
    const templates::Placement* p = m == 0 ? nullptr : table.find(m);
    plan.output_hexes += m == 0 ? 1 : (p ? p->hexes.size() : 0);
  }
  return plan;
}

}  // namespace

std::vector<DualProblem> validate_masks(std::span<const EdgeMask> mask) {
  std::vector<DualProblem> out;
  const auto& table = refinement_table();
  for (std::uint32_t h = 0; h < mask.size(); ++h) {
    if (mask[h] == 0 || table.find(mask[h])) continue;
    DualProblem p{PlanRule::Template, {h}, "hex " + std::to_string(h),
                  "split mask " + templates::to_bits(templates::SplitPattern(mask[h])) + " is filled by no library template", h, {}};
    out.push_back(std::move(p));
  }
  return out;
}

bool pairs(const HexMesh& mesh, std::span<const char> U) { return read_sheets(mesh, U).problems.empty(); }

std::size_t pairing_conflicts(const HexMesh& mesh, std::span<const char> U) { return read_sheets(mesh, U, true).conflicts; }

std::size_t fill_notches(const HexMesh& mesh, std::span<char> U) {
  if (U.size() != mesh.n_hexes()) throw Error("fill_notches: the region is for another mesh");
  std::size_t added = 0;
  std::vector<std::uint32_t> todo;
  for (std::uint32_t h = 0; h < U.size(); ++h)
    if (!U[h]) todo.push_back(h);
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

DualPlan plan_dual(const HexMesh& mesh, std::span<const char> U, const StackRank& rank) {
  if (U.size() != mesh.n_hexes()) throw Error("plan_dual: the region is for another mesh");
  Reading r = read_sheets(mesh, U);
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
          const auto c = static_cast<std::size_t>(r.cls[element(h, g)]);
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
  DualPlan best;
  bool have = false;
  for (const auto& ranks : orders) {
    DualPlan p = mark_order(mesh, U, r, ranks);
    const bool better = !have || (best.problems.empty() ? p.problems.empty() && p.output_hexes < best.output_hexes
                                                       : p.problems.empty());
    if (better) {
      best = std::move(p);
      have = true;
    }
  }
  return best;
}

}  // namespace hexdual::refine::impl
