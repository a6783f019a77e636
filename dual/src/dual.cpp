// Sheet and chord extraction and classification (see dual.hpp for the definitions).
//
// Sheets: one union-find pass over the edges. Each (hex, axis) slot unites its 4
// parallel edges (3 links); the links of all slots generate "opposite in a quad face",
// because a face's two opposite edges are parallel edges of both hexes sharing it.
// The union-find always links the larger root under the smaller, so every parent id is
// lower than its child's and the root of a class is its lowest edge: one ascending pass
// then turns the parent array into sheet labels in place, numbered by lowest edge.
//
// Chords: each (hex, axis) slot has at most two chord neighbours (across its two faces
// normal to the axis), so chords are the paths and cycles of a graph of degree <= 2.
// A plain walk would label them and order them at once, but it is one dependent cache
// miss per step (measured: 42 ms for 10^6 hexes). So the labels come from the same
// min-root union-find as sheets (independent loads), which also gives each chord's
// length, and then the ordered walks run 16 at a time, each into its known CSR range.
#include "hexdual/dual/dual.hpp"
#include "dual_builder.hpp"
#include "union_find.hpp"

#include <algorithm>
#include <numeric>
#ifdef HEXDUAL_DUAL_PROFILE
#include <cstdio>
#include <ctime>
#endif

namespace hexdual {

namespace {

using detail::MinUnionFind;

/// Union-find with a parity bit per element relative to its parent: used to decide
/// whether edge directions can be chosen consistently (orientability).
class ParityUnionFind {
 public:
  explicit ParityUnionFind(std::size_t n) : parent_(n), parity_(n, 0) { std::iota(parent_.begin(), parent_.end(), 0u); }
  /// Root of x; `par` receives x's parity relative to the root.
  std::uint32_t find(std::uint32_t x, std::uint8_t& par) {
    std::uint8_t p = 0;
    // Two passes: first find the root and total parity, then compress the path.
    std::uint32_t r = x;
    while (parent_[r] != r) {
      p ^= parity_[r];
      r = parent_[r];
    }
    par = p;
    std::uint32_t y = x;
    while (parent_[y] != r && parent_[y] != y) {
      const std::uint32_t next = parent_[y];
      const std::uint8_t py = parity_[y];
      parent_[y] = r;
      parity_[y] = p;
      p ^= py;
      y = next;
    }
    return r;
  }
  /// Requires parity(a) ^ parity(b) == rel; returns false on a contradiction.
  bool unite(std::uint32_t a, std::uint32_t b, std::uint8_t rel) {
    std::uint8_t pa = 0, pb = 0;
    const std::uint32_t ra = find(a, pa), rb = find(b, pb);
    if (ra == rb) return (pa ^ pb) == rel;
    if (ra < rb) {
      parent_[rb] = ra;
      parity_[rb] = static_cast<std::uint8_t>(pa ^ pb ^ rel);
    } else {
      parent_[ra] = rb;
      parity_[ra] = static_cast<std::uint8_t>(pa ^ pb ^ rel);
    }
    return true;
  }

 private:
  detail::BigVector<std::uint32_t> parent_;
  detail::BigVector<std::uint8_t> parity_;
};

}  // namespace

void DualBuilder::sheet_labels() {
  const std::uint32_t nh = static_cast<std::uint32_t>(mesh.n_hexes());
  MinUnionFind uf(mesh.n_edges());
  // Union pass. Per (hex, axis) slot, e0 is linked to the other 3 edges with
  // unite_near(), which needs no find in the two common cases: the edge already hangs
  // from e0's parent (the link was made from a neighbouring hex), or the edge is seen
  // for the first time (edge ids grow with the first hex using them, so a hex's new
  // edges are fresh roots) and is hung under e0's parent. Callgrind on 60^3: the sheet passes
  // 314 -> 275 instructions/hex against find(e0) + unite_root() x 3 (408 before this
  // rework in all). Rem's union with splicing lies in between on grids, and made this
  // pass 30% slower on a randomly ordered 60^3 grid.
  // Each slot's e0 is kept in hex_sheet_ (relabelled below), so the count pass reads 12
  // bytes per hex instead of the 48 of hex_edge_ again.
  d.hex_sheet_.resize(3 * std::size_t{nh});
  std::uint32_t* hs = d.hex_sheet_.data();
  const auto unite_hex = [&](std::uint32_t h) {
    for (int a = 0; a < 3; ++a) {
      const HexId hid(h);
      const std::uint32_t e0 = mesh.edge(hid, 4 * a).idx();
      uf.unite_near(e0, mesh.edge(hid, 4 * a + 1).idx());
      uf.unite_near(e0, mesh.edge(hid, 4 * a + 2).idx());
      uf.unite_near(e0, mesh.edge(hid, 4 * a + 3).idx());
      hs[3 * std::size_t{h} + static_cast<std::size_t>(a)] = e0;
    }
  };
  // Prefetching the parents of a hex 8 ahead costs ~25 instructions/hex and ~2% of the
  // extraction on grids (whose edges stay in a window that fits L2) but saves ~15% of
  // this pass on a randomly ordered 60^3 grid, so it stays.
  constexpr std::uint32_t kAhead = 8;  // prefetch distance in hexes
  std::uint32_t hu = 0;
  for (; hu + kAhead < nh; ++hu) {
    for (int le = 0; le < 12; ++le) uf.prefetch(mesh.edge(HexId(hu + kAhead), le).idx());
    unite_hex(hu);
  }
  for (; hu < nh; ++hu) unite_hex(hu);
  // Parents are lower than children: label in one ascending pass, in place, counting
  // each sheet's edges on the way (the CSR offsets of sheet_edges).
  MinUnionFind::Storage& lab = uf.parents();
  auto& eoff = d.sheet_edge_off_;
  eoff.assign(1, 0);
  std::uint32_t next = 0;
  for (std::size_t e = 0; e < lab.size(); ++e) {
    if (lab[e] == e) {
      lab[e] = next++;
      eoff.push_back(0);
    } else {
      lab[e] = lab[lab[e]];
    }
    ++eoff[lab[e] + 1];
  }
  d.edge_sheet_ = std::move(lab);
  d.sheets_.assign(next, Sheet{});
  for (std::size_t x = 0; x < 3 * std::size_t{nh}; ++x) hs[x] = d.edge_sheet_[hs[x]];  // slot's e0 -> its sheet
}

void DualBuilder::sheet_counts(const SheetSubset* sub) {
  const std::size_t nh = mesh.n_hexes(), ns = d.sheets_.size();
  // Per hex: the quads and distinct hexes of each of its 3 sheets.
  auto& S = d.sheets_;
  auto& hoff = d.sheet_hex_off_;
  hoff.assign(ns + 1, 0);
  // Face counts (see sheet_lists()): boundary links and faces crossed twice per sheet,
  // counted here while each hex's sheets are at hand.
  blinks.assign(ns, 0);
  doubles.assign(ns, 0);
  const std::uint32_t* hs = d.hex_sheet_.data();
  const auto count = [&](std::uint32_t h, auto member) {
    const HexId hid(h);
    const std::uint32_t* s = hs + 3 * std::size_t{h};
    const std::uint32_t s0 = s[0], s1 = s[1], s2 = s[2];
    // Distinct sheets of the hex, without branches. A sheet's quads are its distinct
    // hexes plus the repeats of self-intersecting hexes (added below), so n_quads is
    // summed per sheet at the end instead of 3 more increments per hex.
    const bool new1 = s1 != s0, new2 = s2 != s0 && s2 != s1;
    hoff[s0 + 1] += member(s0) ? 1u : 0u;
    hoff[s1 + 1] += new1 && member(s1) ? 1u : 0u;
    hoff[s2 + 1] += new2 && member(s2) ? 1u : 0u;
    // (open is set from blinks at the end.)
    for (int f = 0; f < 6; ++f) {
      if (!mesh.is_boundary(half_face(hid, f))) continue;
      const auto ta = tangent_axes(hex::face_axis(f));
      for (int t : ta)
        if (member(s[t])) ++blinks[s[t]];
    }
    if (!(new1 && new2)) {  // a sheet repeats in h
      if ((s0 == s1 || s0 == s2) && member(s0)) S[s0].self_intersecting = true;
      if (s1 == s2 && member(s1)) S[s1].self_intersecting = true;
      if (s1 == s0 && member(s0)) ++S[s0].n_quads;
      if ((s2 == s0 || s2 == s1) && member(s2)) ++S[s2].n_quads;
      for (int f = 0; f < 6; ++f) {
        const auto ta = tangent_axes(hex::face_axis(f));
        const HalfFaceId hf = half_face(hid, f);
        const HalfFaceId o = mesh.opposite(hf);
        if (s[ta[0]] == s[ta[1]] && member(s[ta[0]]) && (!o.is_valid() || o.idx() > hf.idx())) ++doubles[s[ta[0]]];
      }
    }
  };
  if (sub == nullptr) {
    for (std::uint32_t h = 0; h < nh; ++h) count(h, [](std::uint32_t) { return true; });
  } else {
    for (std::uint32_t h : sub->hexes) count(h, [&](std::uint32_t sh) { return sub->member[sh] != 0; });
  }
  for (std::size_t sh = 0; sh < ns; ++sh) {
    S[sh].n_quads += hoff[sh + 1];
    S[sh].open = blinks[sh] != 0;
  }
}

void DualBuilder::sheet_lists() {
  const std::size_t nh = mesh.n_hexes(), ns = d.sheets_.size();
  auto& S = d.sheets_;
  // Edges, ascending within each sheet (offsets counted while labelling).
  auto& eoff = d.sheet_edge_off_;
  std::partial_sum(eoff.begin(), eoff.end(), eoff.begin());
  d.sheet_edges_.resize(eoff.back());
  {
    detail::BigVector<std::uint32_t> fill(eoff.begin(), eoff.end() - 1);
    for (std::size_t e = 0; e < d.edge_sheet_.size(); ++e)
      d.sheet_edges_[fill[d.edge_sheet_[e]]++] = EdgeId(static_cast<std::uint32_t>(e));
  }
  // Hexes: each distinct sheet of a hex once.
  auto& hoff = d.sheet_hex_off_;
  std::partial_sum(hoff.begin(), hoff.end(), hoff.begin());
  d.sheet_hexes_.resize(hoff.back());
  // Faces. Counting them needs no pass over all faces: every quad has 4 links (faces
  // tangent to its axis), an interior link is seen by 2 quads and a boundary one by 1,
  // so links = (4 quads + boundary links) / 2; and faces = links - faces crossed twice,
  // which lie in self-intersecting hexes only (both counted in sheet_counts()).
  auto& foff = d.sheet_face_off_;
  foff.assign(ns + 1, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    S[s].n_links = static_cast<std::uint32_t>((4 * std::uint64_t{S[s].n_quads} + blinks[s]) / 2);
    S[s].n_faces = static_cast<std::uint32_t>(S[s].n_links - doubles[s]);
    S[s].n_edges = eoff[s + 1] - eoff[s];
    S[s].n_hexes = hoff[s + 1] - hoff[s];
    S[s].euler = static_cast<std::int64_t>(S[s].n_edges) - S[s].n_links + S[s].n_quads;
    foff[s + 1] = foff[s] + S[s].n_faces;
  }
  // Fill faces and hexes in one hex pass: walk the primary half-faces in order, so the
  // face id is a running count.
  d.sheet_faces_.resize(foff.back());
  detail::BigVector<std::uint32_t> fill(foff.begin(), foff.end() - 1);
  detail::BigVector<std::uint32_t> hfill(hoff.begin(), hoff.end() - 1);
  std::uint32_t fid = 0;
  for (std::size_t h = 0; h < nh; ++h) {
    const std::uint32_t* s = &d.hex_sheet_[3 * h];
    const HexId hh(static_cast<std::uint32_t>(h));
    d.sheet_hexes_[hfill[s[0]]++] = hh;
    if (s[1] != s[0]) d.sheet_hexes_[hfill[s[1]]++] = hh;
    if (s[2] != s[0] && s[2] != s[1]) d.sheet_hexes_[hfill[s[2]]++] = hh;
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hid(static_cast<std::uint32_t>(6 * h + static_cast<std::size_t>(f)));
      const HalfFaceId o = mesh.opposite(hid);
      if (o.is_valid() && o.idx() < hid.idx()) continue;
      const auto ta = tangent_axes(hex::face_axis(f));
      const std::uint32_t s0 = s[ta[0]], s1 = s[ta[1]];
      d.sheet_faces_[fill[s0]++] = FaceId(fid);
      if (s1 != s0) d.sheet_faces_[fill[s1]++] = FaceId(fid);
      ++fid;
    }
  }
}

void DualBuilder::chord_labels() {
  const std::uint32_t nh = static_cast<std::uint32_t>(mesh.n_hexes());
  const std::size_t nslots = 3 * std::size_t{nh};
  // 1. Labels: unite each (hex, axis) slot with the slot across each of its two faces
  //    normal to the axis, each interior face once. Unlike a walk, the loads of different
  //    iterations are independent, so the CPU overlaps their cache misses.
  //    The slot of half-face hf = 6*hex + f is 3*hex + f/2 = hf/2, so a link is
  //    (hf/2, opposite(hf)/2) straight off the half-face array (no division by 6), and
  //    unite_near() makes the usual link (the next slot of the chord, a fresh root) a
  //    store. Callgrind on 60^3, chord_labels(): 238 -> 128 instructions/hex. No
  //    prefetch: it measured no faster, even on a randomly ordered 60^3 grid.
  MinUnionFind uf(nslots);
  for (std::uint32_t hf = 0; hf < 6 * nh; ++hf) {
    const std::uint32_t o = mesh.opposite(HalfFaceId(hf)).idx();
    if (o + 1u > hf + 1u) uf.unite_near(hf >> 1, o >> 1);  // o > hf, and not boundary (o + 1 = 0)
  }
  MinUnionFind::Storage& lab = uf.parents();
  auto& off = d.chord_off_;
  off.assign(1, 0);
  std::uint32_t next = 0;
  for (std::size_t x = 0; x < nslots; ++x) {
    if (lab[x] == x) {
      lab[x] = next++;
      off.push_back(0);
    } else {
      lab[x] = lab[lab[x]];
    }
    ++off[lab[x] + 1];
  }
  d.hex_chord_ = std::move(lab);
  std::partial_sum(off.begin(), off.end(), off.begin());
  d.chords_.assign(next, Chord{});
}

void DualBuilder::chord_walks(const ChordCarry* carry) {
  const std::uint32_t nh = static_cast<std::uint32_t>(mesh.n_hexes());
  const std::size_t nslots = 3 * std::size_t{nh};
  const auto& off = d.chord_off_;
  const auto next = static_cast<std::uint32_t>(d.chords_.size());
  auto& C = d.chords_;
  // 2. Starts: an open chord from its first boundary end in slot order, a closed one
  //    (no end found) from its lowest slot through its lower face.
  std::vector<std::uint32_t> start(next, kInvalidIndex);  // entering half-face
  for (std::uint32_t h = 0; h < nh; ++h) {
    const std::uint32_t* c = &d.hex_chord_[3 * std::size_t{h}];
    if (c[0] == c[1] || c[0] == c[2]) C[c[0]].self_intersecting = true;
    if (c[1] == c[2]) C[c[1]].self_intersecting = true;
    for (int a = 0; a < 3; ++a) {
      std::uint32_t& st = start[c[a]];
      if (st != kInvalidIndex && !C[c[a]].closed) continue;  // closed doubles as "no end yet"
      if (mesh.is_boundary(half_face(HexId(h), 2 * a))) st = half_face(HexId(h), 2 * a).idx(), C[c[a]].closed = false;
      else if (mesh.is_boundary(half_face(HexId(h), 2 * a + 1))) st = half_face(HexId(h), 2 * a + 1).idx(), C[c[a]].closed = false;
      else if (st == kInvalidIndex) st = half_face(HexId(h), 2 * a).idx(), C[c[a]].closed = true;
    }
  }
  // 3. Walks, 16 at a time so that their dependent loads overlap. Each chord's length and
  //    place in the CSR are known, so each walk writes its own range.
  d.chord_entries_.resize(nslots);
  HalfFaceId* out = d.chord_entries_.data();
  struct Lane {
    std::uint32_t hf = 0, left = 0;
    HalfFaceId* out = nullptr;
  };
  constexpr int kLanes = 16;  // measured on 100^3: 8 lanes 16 ms, 16 lanes 11 ms, 32 lanes 13 ms
  std::array<Lane, kLanes> lanes{};
  std::uint32_t next_chord = 0;
  auto refill = [&](Lane& l) {
    while (next_chord < next) {
      const std::uint32_t c = next_chord++;
      if (carry != nullptr && carry->copy(c, start[c], out + off[c])) continue;
      l = {start[c], off[c + 1] - off[c], out + off[c]};
      return true;
    }
    return false;
  };
  int active = 0;
  for (Lane& l : lanes) active += refill(l) ? 1 : 0;
  for (int i = active; i < kLanes; ++i) lanes[i].left = 0;
  while (active > 0) {
    for (Lane& l : lanes) {
      if (l.left == 0) continue;
      *l.out++ = HalfFaceId(l.hf);
      if (--l.left == 0) {
        if (!refill(l)) --active;
        continue;
      }
      l.hf = mesh.opposite(HalfFaceId(l.hf ^ 1u)).idx();
    }
  }
  for (std::uint32_t c = 0; c < next; ++c) {
    Chord& ch = C[c];
    ch.length = off[c + 1] - off[c];
    const HalfFaceId e0 = d.chord_entries_[off[c]];
    const auto ta = tangent_axes(hex::face_axis(local_face_of(e0)));
    const std::uint32_t* hs = &d.hex_sheet_[3 * std::size_t{hex_of(e0).idx()}];
    const std::uint32_t s0 = hs[ta[0]], s1 = hs[ta[1]];
    ch.sheets = {SheetId(std::min(s0, s1)), SheetId(std::max(s0, s1))};
  }
}

void DualBuilder::classify(const SheetSubset* sub) {
  const std::size_t nh = mesh.n_hexes(), ne = mesh.n_edges();
  auto& S = d.sheets_;
  const auto& cells = mesh.cells();
  d.classified_ = true;
  // Every pass below visits hexes and edges only through these, so that a subset (the
  // sheets an edit touched, update_dual) costs what its hexes cost. Every hex crossing a
  // sheet edge carries that sheet, so the subset's hexes see everything its sheets need.
  const auto member = [&](std::uint32_t sheet) { return sub == nullptr || sub->member[sheet] != 0; };
  const auto for_hexes = [&](auto&& f) {
    if (sub == nullptr)
      for (std::size_t h = 0; h < nh; ++h) f(h);
    else
      for (std::uint32_t h : sub->hexes) f(std::size_t{h});
  };
  const auto for_edges = [&](auto&& f) {
    if (sub == nullptr)
      for (std::uint32_t e = 0; e < ne; ++e) f(e);
    else
      for (std::uint32_t e : sub->edges) f(e);
  };

  // Orientability: direct each edge from its lower to its higher vertex id; within a
  // (hex, axis) slot the 4 edges must keep their relative directions.
  {
    ParityUnionFind uf(ne);
    for_hexes([&](std::size_t h) {
      const HexCell& c = cells[h];
      for (int a = 0; a < 3; ++a) {
        if (!member(d.hex_sheet_[3 * h + std::size_t(a)])) continue;
        const int le0 = 4 * a;
        const auto flip = [&](int le) {
          return static_cast<std::uint8_t>(c[hex::kEdgeCorners[le][0]] > c[hex::kEdgeCorners[le][1]]);
        };
        const std::uint32_t e0 = mesh.edge(HexId(static_cast<std::uint32_t>(h)), le0).idx();
        const std::uint8_t f0 = flip(le0);
        for (int j = 1; j < 4; ++j) {
          const int le = le0 + j;
          if (!uf.unite(e0, mesh.edge(HexId(static_cast<std::uint32_t>(h)), le).idx(), static_cast<std::uint8_t>(f0 ^ flip(le))))
            S[d.edge_sheet_[e0]].orientable = false;
        }
      }
    });
  }

  // Boundary loops: unite the opposite edges of every boundary face; each class of
  // boundary edges is one loop. Also count boundary faces per edge: more than 2 means
  // several open fans, a non-manifold edge.
  detail::BigVector<std::uint8_t> bfaces(ne, 0);  // boundary faces at each edge (saturating)
  {
    MinUnionFind uf(ne);
    for_hexes([&](std::size_t hh) {
      for (int f = 0; f < 6; ++f) {
        const HexId h(static_cast<std::uint32_t>(hh));
        if (!mesh.is_boundary(half_face(h, f))) continue;
        const auto& fe = hex::kFaceEdges[f];
        std::array<std::uint32_t, 4> e{};
        for (int i = 0; i < 4; ++i) {
          e[i] = mesh.edge(h, fe[i]).idx();
          if (bfaces[e[i]] < 255) ++bfaces[e[i]];
        }
        uf.unite_root(uf.find(e[0]), e[2]);
        uf.unite_root(uf.find(e[1]), e[3]);
      }
    });
    for_edges([&](std::uint32_t e) {
      if (bfaces[e] == 0) return;
      if (bfaces[e] != 2) S[d.edge_sheet_[e]].manifold = false;
      if (uf.find(e) == e) ++S[d.edge_sheet_[e]].boundary_loops;
    });
  }

  // Interior edges whose valence is not 4 are rare: there the kernel's fan walk is
  // affordable and tells whether all hexes at the edge form one fan. (A boundary edge
  // with 2 boundary faces and a further closed fan is not detected.)
  {
    detail::BigVector<std::uint32_t> val(ne, 0);
    for_hexes([&](std::size_t h) {
      for (int le = 0; le < 12; ++le) ++val[mesh.edge(HexId(static_cast<std::uint32_t>(h)), le).idx()];
    });
    for_edges([&](std::uint32_t e) {
      if (val[e] == 4 || bfaces[e] != 0 || !S[d.edge_sheet_[e]].manifold) return;
      const EdgeId eid(e);
      if (mesh.edge_fan(eid).size() != val[e]) S[d.edge_sheet_[e]].manifold = false;
    });
  }

  // Self-touching needs two distinct edges of one sheet at a vertex. Prefilter: list
  // each edge once (at its first hex slot) as (endpoint, sheet) for both endpoints,
  // bucket by vertex, and keep the vertices where a sheet repeats: rare, and only
  // those get the exact test below. (Visiting every vertex's hexes instead cost ~150 ns
  // per vertex.) The temporaries use the huge-page allocator: fresh 4 KiB pages cost
  // more than this pass on the VMs we measure on.
  std::vector<std::uint32_t> candidates;
  {
    const std::size_t nv = mesh.n_vertices();
    detail::BigVector<std::uint64_t> seen((ne + 63) / 64, 0);
    detail::BigVector<std::array<std::uint32_t, 2>> rec;  // (vertex, sheet)
    rec.reserve(2 * (sub == nullptr ? ne : sub->edges.size()));
    for_hexes([&](std::size_t h) {
      const HexCell& c = cells[h];
      for (int le = 0; le < 12; ++le) {
        const std::uint32_t e = mesh.edge(HexId(static_cast<std::uint32_t>(h)), le).idx();
        if ((seen[e >> 6] >> (e & 63)) & 1u) continue;
        seen[e >> 6] |= std::uint64_t{1} << (e & 63);
        const std::uint32_t sh = d.edge_sheet_[e];
        if (!member(sh)) continue;
        rec.push_back({c[hex::kEdgeCorners[le][0]], sh});
        rec.push_back({c[hex::kEdgeCorners[le][1]], sh});
      }
    });
    detail::BigVector<std::uint32_t> off(nv + 1, 0), sheets_at(rec.size());
    for (const auto& r : rec) ++off[r[0] + 1];
    std::partial_sum(off.begin(), off.end(), off.begin());
    {
      detail::BigVector<std::uint32_t> fill(off.begin(), off.end() - 1);
      for (const auto& r : rec) sheets_at[fill[r[0]]++] = r[1];
    }
    for (std::uint32_t v = 0; v < nv; ++v) {
      bool repeat = false;
      for (std::uint32_t i = off[v]; i < off[v + 1] && !repeat; ++i)
        for (std::uint32_t j = off[v]; j < i && !repeat; ++j) repeat = sheets_at[i] == sheets_at[j];
      if (repeat) candidates.push_back(v);
    }
  }
  // Self-touching: at each vertex, the sheet edges there, grouped by sheet; two
  // distinct edges of one sheet must share a hex at that vertex.
  {
    struct Item {
      std::uint32_t sheet, edge, hex;
    };
    std::vector<Item> items;
    for (std::uint32_t v : candidates) {
      items.clear();
      for (std::uint32_t h : mesh.vertex_hexes(VertexId(v))) {
        const HexCell& c = cells[h];
        int corner = 0;
        while (c[corner] != v) ++corner;
        for (int a = 0; a < 3; ++a)
          items.push_back({d.hex_sheet_[3 * std::size_t{h} + static_cast<std::size_t>(a)],
                           mesh.edge(HexId(h), hex::kCornerEdges[corner][a]).idx(), h});
      }
      std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) {
        return x.sheet != y.sheet ? x.sheet < y.sheet : (x.edge != y.edge ? x.edge < y.edge : x.hex < y.hex);
      });
      for (std::size_t i = 0; i < items.size();) {
        std::size_t j = i;
        while (j < items.size() && items[j].sheet == items[i].sheet) ++j;
        // [i, j): one sheet. Distinct edges in it, each with its hexes (sorted).
        if (member(items[i].sheet) && items[j - 1].edge != items[i].edge && !S[items[i].sheet].self_touching) {
          for (std::size_t p = i; p < j && !S[items[i].sheet].self_touching; ++p) {
            if (p > i && items[p].edge == items[p - 1].edge) continue;  // first item of each edge
            for (std::size_t q = p + 1; q < j; ++q) {
              if (items[q].edge == items[p].edge || items[q].edge == items[q - 1].edge) continue;
              // Do the edges items[p].edge and items[q].edge share a hex?
              bool share = false;
              for (std::size_t x = p; x < j && items[x].edge == items[p].edge && !share; ++x)
                for (std::size_t y = q; y < j && items[y].edge == items[q].edge; ++y)
                  if (items[x].hex == items[y].hex) share = true;
              if (!share) {
                S[items[i].sheet].self_touching = true;
                break;
              }
            }
          }
        }
        i = j;
      }
    }
  }

  for (std::uint32_t si = 0; si < S.size(); ++si) {
    if (!member(si)) continue;
    Sheet& s = S[si];
    const std::int64_t k = 2 - s.euler - static_cast<std::int64_t>(s.boundary_loops);
    if (s.orientable) {
      s.genus = static_cast<int>(k / 2);
      s.crosscaps = 0;
    } else {
      s.genus = -1;
      s.crosscaps = static_cast<int>(k);
    }
  }
}

std::uint64_t mesh_fingerprint(const HexMesh& mesh) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint64_t v) { h = (h ^ v) * 1099511628211ull; };
  mix(mesh.n_vertices());
  for (const HexCell& c : mesh.cells()) {
    // Two ids a step: the hash pass stays a small part of the dual's build.
    for (std::size_t k = 0; k < 8; k += 2) mix(std::uint64_t(c[k]) | std::uint64_t(c[k + 1]) << 32);
  }
  return h;
}

bool DualStructure::is_dual_of(const HexMesh& mesh) const {
  return n_hexes() == mesh.n_hexes() && mesh_fingerprint_ == hexdual::mesh_fingerprint(mesh);
}

void DualStructure::require_dual_of(const HexMesh& mesh, const char* who) const {
  if (!is_dual_of(mesh))
    throw Error(std::string(who) + ": the dual given is not the dual of this mesh (" + std::to_string(n_hexes()) +
                " hexes against the mesh's " + std::to_string(mesh.n_hexes()) +
                (n_hexes() == mesh.n_hexes() ? ", other cells" : "") + "): compute it with compute_dual(mesh)");
}

DualStructure compute_dual(const HexMesh& mesh, const DualOptions& options) {
  DualBuilder b(mesh);
  b.set_fingerprint();
#ifdef HEXDUAL_DUAL_PROFILE  // phase timings for tuning (CPU time), off in normal builds
  auto t = [c = std::clock()](const char* what) mutable {
    const auto n = std::clock();
    std::fprintf(stderr, "  %s %.1f ms\n", what, 1000.0 * double(n - c) / CLOCKS_PER_SEC);
    c = n;
  };
#else
  auto t = [](const char*) {};
#endif
  b.sheet_labels();
  b.sheet_counts();
  t("sheets");
  b.sheet_lists();
  t("sheet lists");
  b.chord_labels();
  b.chord_walks();
  t("chords");
  if (options.classify) b.classify();
  t("classify");
  return std::move(b.d);
}

std::array<SheetId, 2> DualStructure::sheets_of(HalfFaceId hf) const {
  const auto ta = tangent_axes(hex::face_axis(local_face_of(hf)));
  return {sheet_of(hex_of(hf), ta[0]), sheet_of(hex_of(hf), ta[1])};
}

std::vector<HexId> DualStructure::chord_hexes(ChordId c) const {
  std::vector<HexId> out;
  for (HalfFaceId hf : chord_entries(c)) out.push_back(hex_of(hf));
  return out;
}

std::array<HalfFaceId, 2> DualStructure::chord_ends(ChordId c) const {
  if (chords_[c.idx()].closed) return {};
  const auto e = chord_entries(c);
  return {e.front(), HalfFaceId(e.back().idx() ^ 1u)};
}

std::size_t DualStructure::memory_bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return b(sheets_) + b(chords_) + b(hex_sheet_) + b(hex_chord_) + b(edge_sheet_) + b(sheet_edge_off_) +
         b(sheet_face_off_) + b(sheet_hex_off_) + b(chord_off_) + b(sheet_edges_) + b(sheet_faces_) +
         b(sheet_hexes_) + b(chord_entries_);
}

EdgeValences edge_valences(const HexMesh& mesh) {
  EdgeValences r;
  const std::size_t ne = mesh.n_edges();
  r.valence.assign(ne, 0);
  r.boundary.assign(ne, false);
  for (const HexId h : mesh.hexes())
    for (int le = 0; le < 12; ++le) ++r.valence[mesh.edge(h, le).idx()];
  for (std::uint32_t hf = 0; hf < mesh.n_half_faces(); ++hf) {
    const HalfFaceId hid(hf);
    if (!mesh.is_boundary(hid)) continue;
    for (int le : hex::kFaceEdges[local_face_of(hid)]) r.boundary[mesh.edge(hex_of(hid), le).idx()] = true;
  }
  for (std::uint32_t e = 0; e < ne; ++e) {
    auto& hist = r.boundary[e] ? r.boundary_histogram : r.interior_histogram;
    if (hist.size() <= r.valence[e]) hist.resize(r.valence[e] + 1, 0);
    ++hist[r.valence[e]];
    if (r.valence[e] != (r.boundary[e] ? 2u : 4u)) r.singular.push_back(EdgeId(e));
  }
  return r;
}

}  // namespace hexdual
