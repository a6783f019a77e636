// update_dual: the dual of an edited mesh from the dual of the mesh before the edit,
// recomputing only the sheets and chords the edit touched (see dual.hpp for the
// contract and the argument why the other classes are unchanged).
//
// Outline:
//  1. Clean hexes: images of old hexes with the same corners, each corner the image of
//     exactly one old vertex (so their edges and faces are those of their originals).
//  2. Touched old classes: the sheets and chords of deleted and unclean old hexes.
//  3. Labels: a clean slot of an untouched old class keeps that class as a provisional
//     label; the other slots (the region) are labelled by their new class: sheets by a
//     union-find over the region's edges, chords by walks across shared faces. An old
//     class that the region reaches (a new hex glued onto unchanged ones) joins it whole.
//  4. Canonical numbering, exactly as compute_dual's: sheets by lowest edge, chords by
//     lowest slot; then compute_dual's own list and walk phases (DualBuilder) run on the
//     labels, and classification runs on the touched sheets only, the records of the
//     others being copied.
// Edge and face ids are ranks in the rebuilt kernel, so step 4 is linear in the mesh; it
// replaces the two union-find passes and the classification of untouched sheets, which
// are what compute_dual spends its time on.
#include <algorithm>
#include <string>

#include "dual_builder.hpp"
#include "union_find.hpp"
#include "hexdual/core/error.hpp"

namespace hexdual {

namespace {

/// Labels every slot whose label is kInvalidIndex with a fresh label per class, walking
/// each class with `neighbours(slot, push)`; returns the next free label. Labels below
/// `first` are carried-over old classes: a walk that reaches one (a new hex glued to an
/// unchanged region: the old class grows) takes it in whole with `absorb(label, push)`,
/// which pushes all its slots and marks it touched.
template <class Neighbours, class Absorb>
std::uint32_t label_touched(detail::BigVector<std::uint32_t>& label, std::uint32_t first, Neighbours&& neighbours,
                            Absorb&& absorb) {
  std::uint32_t next = first;
  std::vector<std::uint32_t> stack;
  for (std::size_t x = 0; x < label.size(); ++x) {
    if (label[x] != kInvalidIndex) continue;
    const std::uint32_t l = next++;
    const auto push = [&](std::uint32_t z) {
      if (label[z] == l) return;
      if (label[z] != kInvalidIndex) {
        absorb(label[z], [&](std::uint32_t y) {
          label[y] = l;
          stack.push_back(y);
        });
        return;
      }
      label[z] = l;
      stack.push_back(z);
    };
    push(static_cast<std::uint32_t>(x));
    while (!stack.empty()) {
      const std::uint32_t y = stack.back();
      stack.pop_back();
      neighbours(y, push);
    }
  }
  return next;
}

}  // namespace

DualUpdate update_dual(const DualStructure& old, const HexMesh& old_mesh, const HexMesh& mesh, const MeshChange& change,
                       const DualOptions& options) {
  return DualBuilder(mesh).update(old, old_mesh, change, options);
}

DualUpdate DualBuilder::update(const DualStructure& old, const HexMesh& old_mesh, const MeshChange& change,
                               const DualOptions& options) {
  const std::size_t onh = old_mesh.n_hexes(), nh = mesh.n_hexes(), nv = mesh.n_vertices();
  old.require_dual_of(old_mesh, "update_dual");
  set_fingerprint();
  if (change.new_hex_of_old.size() != onh || change.new_vertex_of_old.size() != old_mesh.n_vertices())
    throw Error("update_dual: the change maps " + std::to_string(change.new_hex_of_old.size()) + " hexes and " +
                std::to_string(change.new_vertex_of_old.size()) + " vertices, the old mesh has " +
                std::to_string(onh) + " and " + std::to_string(old_mesh.n_vertices()));

  // 1. Clean hexes.
  detail::BigVector<std::uint32_t> old_of_new(nh, kInvalidIndex);
  for (std::uint32_t h = 0; h < onh; ++h) {
    const std::uint32_t n = change.new_hex_of_old[h];
    if (n == kInvalidIndex) continue;
    if (n >= nh || old_of_new[n] != kInvalidIndex)
      throw Error("update_dual: old hex " + std::to_string(h) + " maps to new hex " + std::to_string(n) +
                  (n >= nh ? ", out of range" : ", which another old hex maps to"));
    old_of_new[n] = h;
  }
  detail::BigVector<std::uint8_t> preimages(nv, 0);  // saturating at 2
  for (std::uint32_t v : change.new_vertex_of_old) {
    if (v == kInvalidIndex) continue;
    if (v >= nv) throw Error("update_dual: an old vertex maps to vertex " + std::to_string(v) + ", out of range");
    if (preimages[v] < 2) ++preimages[v];
  }
  // Same corners, in order; then the hexes at vertices with other than one preimage
  // (new or merged ones: few) are unclean too.
  detail::BigVector<std::uint8_t> clean(nh, 0);
  for (std::size_t h = 0; h < nh; ++h) {
    const std::uint32_t o = old_of_new[h];
    if (o == kInvalidIndex) continue;
    const HexCell& oc = old_mesh.cells()[o];
    HexCell mapped;
    for (int i = 0; i < 8; ++i) mapped[i] = change.new_vertex_of_old[oc[i]];
    clean[h] = mapped == mesh.cells()[h] ? 1 : 0;
  }
  for (std::uint32_t v = 0; v < nv; ++v)
    if (preimages[v] != 1)
      for (std::uint32_t h : mesh.vertex_hexes(VertexId(v))) clean[h] = 0;
  std::vector<std::uint32_t> dirty;  // the unclean new hexes
  for (std::uint32_t h = 0; h < nh; ++h)
    if (!clean[h]) dirty.push_back(h);

  // 2. Touched old sheets and chords.
  std::vector<char> old_sheet_touched(old.n_sheets(), 0), old_chord_touched(old.n_chords(), 0);
  for (std::uint32_t h = 0; h < onh; ++h) {
    const std::uint32_t n = change.new_hex_of_old[h];
    if (n != kInvalidIndex && clean[n]) continue;
    for (int a = 0; a < 3; ++a) {
      old_sheet_touched[old.sheet_of(HexId(h), a).idx()] = 1;
      old_chord_touched[old.chord_of(HexId(h), a).idx()] = 1;
    }
  }

  // 3. Provisional labels: old ids for carried-over classes, fresh ones from the walks.
  const std::size_t nslots = 3 * nh;
  detail::BigVector<std::uint32_t> sheet_label(nslots, kInvalidIndex), chord_label(nslots, kInvalidIndex);
  for (std::size_t h = 0; h < nh; ++h) {
    if (!clean[h]) continue;
    const HexId o(old_of_new[h]);
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t s = old.sheet_of(o, a).idx(), c = old.chord_of(o, a).idx();
      if (!old_sheet_touched[s]) sheet_label[3 * h + std::size_t(a)] = s;
      if (!old_chord_touched[c]) chord_label[3 * h + std::size_t(a)] = c;
    }
  }
  const auto old_ns = static_cast<std::uint32_t>(old.n_sheets()), old_nc = static_cast<std::uint32_t>(old.n_chords());
  // Sheets. The region is every slot without a carried label. A carried class can share
  // an edge only with a slot of an unclean hex (two clean slots sharing an edge shared it
  // before, so were in one old class): such a glued-on class joins the region whole, and
  // its hexes are around the unclean hexes' vertices. The region's classes are then its
  // edge classes, from a union-find over the region's slots only.
  const std::size_t ne = mesh.n_edges();
  const auto edge_of = [&](std::size_t x, int j) {
    return mesh.edge(HexId(static_cast<std::uint32_t>(x / 3)), 4 * int(x % 3) + j).idx();
  };
  {
    detail::BigVector<std::uint64_t> dirty_edge((ne + 63) / 64, 0);
    const auto marked = [&](std::uint32_t e) { return ((dirty_edge[e >> 6] >> (e & 63)) & 1u) != 0; };
    for (std::uint32_t h : dirty)
      for (int le = 0; le < 12; ++le) {
        const std::uint32_t e = mesh.edge(HexId(h), le).idx();
        dirty_edge[e >> 6] |= std::uint64_t{1} << (e & 63);
      }
    for (std::uint32_t h : dirty)
      for (std::uint32_t v : mesh.cell(HexId(h)))
        for (std::uint32_t h2 : mesh.vertex_hexes(VertexId(v)))
          for (int a = 0; a < 3; ++a) {
            const std::size_t x = 3 * std::size_t{h2} + std::size_t(a);
            const std::uint32_t c = sheet_label[x];
            if (c == kInvalidIndex || !(marked(edge_of(x, 0)) || marked(edge_of(x, 1)) || marked(edge_of(x, 2)) || marked(edge_of(x, 3))))
              continue;
            old_sheet_touched[c] = 1;
            for (HexId ho : old.sheet_hexes(SheetId(c)))
              for (int b = 0; b < 3; ++b)
                if (old.sheet_of(ho, b).idx() == c) sheet_label[3 * std::size_t{change.new_hex_of_old[ho.idx()]} + std::size_t(b)] = kInvalidIndex;
          }
  }
  // The region, and whether relabelling it costs less than relabelling everything (an
  // edit whose sheets cross most of the mesh, e.g. dicing a grid sheet: measured on
  // 100^3, the region's union-find and walks then took 129 ms against 71 ms for the
  // whole label passes).
  std::vector<std::uint32_t> region;
  for (std::size_t x = 0; x < nslots; ++x)
    if (sheet_label[x] == kInvalidIndex) region.push_back(static_cast<std::uint32_t>(x));
  const bool relabel_all = static_cast<double>(region.size()) > options.update_relabel_above * static_cast<double>(nslots);
  std::vector<std::uint32_t> carried_sheet(old_ns, kInvalidIndex);  // carried old sheet -> its new id
  ChordCarry carry{old, change.new_hex_of_old, {}};
  if (relabel_all) {
    sheet_labels();
    chord_labels();
    for (std::size_t x = 0; x < nslots; ++x)
      if (sheet_label[x] != kInvalidIndex) carried_sheet[sheet_label[x]] = d.hex_sheet_[x];
  } else {
    detail::MinUnionFind edge_uf(ne);
    for (std::uint32_t x : region) {
      std::uint32_t r = edge_uf.find(edge_of(x, 0));
      for (int j = 1; j < 4; ++j) r = edge_uf.unite_root(r, edge_of(x, j));
    }
    for (std::uint32_t x : region) sheet_label[x] = old_ns + edge_uf.find(edge_of(x, 0));
    const std::uint32_t sheet_labels_end = old_ns + static_cast<std::uint32_t>(ne);
    const auto absorb_chord = [&](std::uint32_t c, auto&& set) {
      old_chord_touched[c] = 1;
      for (HalfFaceId hf : old.chord_entries(ChordId(c)))
        set(3 * change.new_hex_of_old[hex_of(hf).idx()] + static_cast<std::uint32_t>(hex::face_axis(local_face_of(hf))));
    };
    // Chords: slot (h, a) meets the slots across h's two faces normal to a.
    const std::uint32_t chord_labels_end = label_touched(chord_label, old_nc, [&](std::uint32_t x, auto&& push) {
      const HexId h(x / 3);
      const int a = static_cast<int>(x % 3);
      for (int f = 2 * a; f < 2 * a + 2; ++f) {
        const HalfFaceId o = mesh.opposite(half_face(h, f));
        if (o.is_valid()) push(3 * hex_of(o).idx() + static_cast<std::uint32_t>(hex::face_axis(local_face_of(o))));
      }
    }, absorb_chord);

    // 4. Canonical numbering. Edge ids are ranks of each edge's first slot 12*hex+le, so
    //    a scan of the slots meets the edges first in increasing id order: numbering
    //    sheets by first sight there is numbering them by lowest edge.
    detail::BigVector<std::uint32_t> sheet_id(sheet_labels_end, kInvalidIndex);
    d.edge_sheet_.resize(ne);
    d.sheet_edge_off_.assign(1, 0);
    std::uint32_t n_sheets = 0, next_edge = 0;
    for (std::uint32_t h = 0; h < nh; ++h)
      for (int le = 0; le < 12; ++le) {
        if (mesh.edge(HexId(h), le).idx() != next_edge) continue;
        std::uint32_t& sh = sheet_id[sheet_label[3 * std::size_t{h} + std::size_t(hex::edge_axis(le))]];
        if (sh == kInvalidIndex) {
          sh = n_sheets++;
          d.sheet_edge_off_.push_back(0);
        }
        d.edge_sheet_[next_edge++] = sh;
        ++d.sheet_edge_off_[sh + 1];
      }
    d.sheets_.assign(n_sheets, Sheet{});
    d.hex_sheet_.resize(nslots);
    for (std::size_t x = 0; x < nslots; ++x) d.hex_sheet_[x] = sheet_id[sheet_label[x]];
    for (std::uint32_t l = 0; l < old_ns; ++l) carried_sheet[l] = sheet_id[l];

    detail::BigVector<std::uint32_t> chord_id(chord_labels_end, kInvalidIndex);
    std::uint32_t n_chords = 0;
    d.hex_chord_.resize(nslots);
    d.chord_off_.assign(1, 0);
    for (std::size_t x = 0; x < nslots; ++x) {
      std::uint32_t& c = chord_id[chord_label[x]];
      if (c == kInvalidIndex) {
        c = n_chords++;
        d.chord_off_.push_back(0);
      }
      d.hex_chord_[x] = c;
      ++d.chord_off_[c + 1];
    }
    for (std::uint32_t c = 0; c < n_chords; ++c) d.chord_off_[c + 1] += d.chord_off_[c];
    d.chords_.assign(n_chords, Chord{});
    carry.old_chord.assign(n_chords, kInvalidIndex);
    for (std::uint32_t l = 0; l < old_nc; ++l)
      if (chord_id[l] != kInvalidIndex) carry.old_chord[chord_id[l]] = l;
  }
  const std::size_t n_sheets = d.sheets_.size(), n_chords = d.chords_.size();

  // Updated: the classes holding a slot without a carried label (a glued-on old class
  // holds the unclean slot it is glued to).
  DualUpdate r;
  {
    std::vector<char> us(n_sheets, 0), uc(n_chords, 0);
    for (std::size_t x = 0; x < nslots; ++x) {
      if (sheet_label[x] == kInvalidIndex || sheet_label[x] >= old_ns) us[d.hex_sheet_[x]] = 1;
      if (chord_label[x] == kInvalidIndex || chord_label[x] >= old_nc) uc[d.hex_chord_[x]] = 1;
    }
    for (std::uint32_t i = 0; i < n_sheets; ++i)
      if (us[i]) r.updated_sheets.push_back(SheetId(i));
    for (std::uint32_t i = 0; i < n_chords; ++i)
      if (uc[i]) r.updated_chords.push_back(ChordId(i));
  }

  // The touched sheets, with their hexes and edges in ascending order: the count and
  // classification passes then walk the mesh in order (a sheet-by-sheet order made
  // classifying a diced 100^3 grid 2.5x slower).
  SheetSubset sub;
  sub.member.assign(n_sheets, 0);
  for (SheetId s : r.updated_sheets) sub.member[s.idx()] = 1;
  for (std::size_t x = 0; x < nslots; x += 3) {
    const std::uint32_t* hs = &d.hex_sheet_[x];
    if (sub.member[hs[0]] || sub.member[hs[1]] || sub.member[hs[2]]) sub.hexes.push_back(static_cast<std::uint32_t>(x / 3));
  }
  // Counts: the touched sheets' from their hexes; a carried-over sheet has its old
  // record's (the per-sheet face counts follow from it: links = (4 quads + boundary
  // links) / 2, faces = links - faces crossed twice, see sheet_lists()).
  sheet_counts(&sub);
  for (std::uint32_t s = 0; s < old_ns; ++s) {
    if (old_sheet_touched[s] || carried_sheet[s] == kInvalidIndex) continue;
    const std::uint32_t n = carried_sheet[s];
    const Sheet& from = old.sheet(SheetId(s));
    Sheet& to = d.sheets_[n];
    to.n_quads = from.n_quads;
    to.open = from.open;
    to.self_intersecting = from.self_intersecting;
    d.sheet_hex_off_[n + 1] = from.n_hexes;
    blinks[n] = 2 * std::uint64_t{from.n_links} - 4 * std::uint64_t{from.n_quads};
    doubles[n] = from.n_links - from.n_faces;
    if (options.classify && old.classified()) {  // and the classification
      to.orientable = from.orientable;
      to.manifold = from.manifold;
      to.self_touching = from.self_touching;
      to.boundary_loops = from.boundary_loops;
      to.genus = from.genus;
      to.crosscaps = from.crosscaps;
    }
  }
  sheet_lists();
  chord_walks(relabel_all ? nullptr : &carry);

  if (options.classify) {
    if (!old.classified()) {
      classify();
    } else {
      for (std::uint32_t e = 0; e < ne; ++e)
        if (sub.member[d.edge_sheet_[e]]) sub.edges.push_back(e);
      classify(&sub);
    }
  }
  r.dual = std::move(d);
  return r;
}

}  // namespace hexdual
