#include "reports.hpp"

#include "smooth_cli.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

#include "cli.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/surfaces.hpp"

namespace hexdual::cli {
namespace {

template <class T, class F>
void list(RecordWriter& j, const std::string& key, const std::vector<T>& v, std::size_t list_max, F&& fn) {
  j.key(key).begin_array();
  for (std::size_t i = 0; i < v.size() && i < list_max; ++i) fn(v[i]);
  j.end_array();
}

void half_face(RecordWriter& j, HalfFaceId hf) {
  j.begin_array().value(static_cast<long long>(hex_of(hf).idx())).value(local_face_of(hf)).end_array();
}

void histogram_json(RecordWriter& j, const std::vector<std::uint64_t>& h) {
  j.begin_array();
  for (std::uint64_t v : h) j.value(static_cast<long long>(v));
  j.end_array();
}

}  // namespace

void info_record(RecordWriter& j, const HexMesh& mesh, std::optional<std::pair<std::size_t, std::size_t>> table,
                 const std::vector<std::string>* notes) {
  const BoundingBox bb = bounding_box(mesh.points());
  const auto structured = recognise_structured(mesh);
  j.begin_object();
  j.key("hexes").value(mesh.n_hexes()).key("vertices").value(mesh.n_vertices());
  j.key("faces").value(mesh.n_faces()).key("edges").value(mesh.n_edges());
  j.key("boundary_faces").value(mesh.n_boundary_faces());
  j.key("bbox");
  if (bb.empty()) {
    j.null();
  } else {
    j.begin_array();
    for (const Vec3& p : {bb.min, bb.max}) j.begin_array().value(p.x).value(p.y).value(p.z).end_array();
    j.end_array();
  }
  j.key("structured");
  if (structured) j.begin_array().value((*structured)[0]).value((*structured)[1]).value((*structured)[2]).end_array();
  else j.null();
  if (table) j.key("complete_hexes").value(table->first).key("nodes_without_coordinates").value(table->second);
  j.key("side_sets").begin_array();
  for (const SideSet& s : mesh.side_sets())
    j.begin_object().key("id").value(s.id).key("name").value(s.name).key("faces").value(s.faces.size()).end_object();
  j.end_array();
  j.key("node_sets").begin_array();
  for (const NodeSet& s : mesh.node_sets())
    j.begin_object().key("id").value(s.id).key("name").value(s.name).key("vertices").value(s.vertices.size()).end_object();
  j.end_array();
  if (notes && !notes->empty()) {  // only when the read had something to say: Mesh.info() has none
    j.key("notes").begin_array();
    for (const std::string& n : *notes) j.value(n);
    j.end_array();
  }
  j.end_object();
}

std::string info_json(const HexMesh& mesh, std::optional<std::pair<std::size_t, std::size_t>> table,
                      const std::vector<std::string>* notes) {
  Json j;
  info_record(j, mesh, table, notes);
  return j.str();
}

void orient_record(RecordWriter& j, const std::string& input, const OrientResult& r,
                   const std::optional<std::string>& output, std::size_t list_max) {
  j.begin_object();
  j.key("input").value(input).key("cells").value(r.cells).key("flipped").value(r.flipped);
  j.key("components").value(r.components.size());
  list(j, "component_list", r.components, list_max, [&](const OrientedComponent& c) {
    j.begin_object();
    j.key("first_cell").value(static_cast<long long>(c.first_cell)).key("cells").value(c.cells);
    j.key("flipped").value(c.flipped).key("turned").value(c.turned).key("volume").value(c.volume);
    j.end_object();
  });
  j.key("output");
  if (output) j.value(*output);
  else j.null();
  j.end_object();
}

std::pair<ConformityReport, bool> check_file(const std::string& path) {
  try {
    return {check_conformity(read_any_mesh(path).mesh), false};
  } catch (const TopologyError& e) {
    if (e.kind() != TopologyError::Kind::FaceOverShared && e.kind() != TopologyError::Kind::InconsistentOrientation)
      throw;
    if (is_node_table_path(path)) throw;
    const RawMesh raw = read_raw_mesh(path);
    return {check_cells(raw.points, raw.cells), true};
  }
}

void export_sheets(const HexMesh& mesh, const DualStructure& d, const std::string& dir, const std::string& ext) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create directory: " + ec.message());
  std::vector<SheetId> all;
  for (std::uint32_t s = 0; s < d.n_sheets(); ++s) {
    const SheetId sid(s);
    all.push_back(sid);
    write_surface(sheet_surface(mesh, d, sid), (std::filesystem::path(dir) / ("sheet_" + std::to_string(s) + "." + ext)).string());
  }
  write_surface(boundary_surface(mesh), (std::filesystem::path(dir) / ("boundary." + ext)).string());
  write_sheets_vtk(mesh, d, all, (std::filesystem::path(dir) / "sheets.vtk").string());
}

void conformity_record(RecordWriter& j, const ConformityReport& r, bool kernel_refused, std::size_t list_max) {
  j.begin_object();
  j.key("conforming").value(r.conforming);
  j.key("dangling_chords").value(r.dangling_chords);
  j.key("hanging_nodes").value(r.hanging_nodes);
  j.key("boundary_contacts").value(r.boundary_contacts);
  j.key("faces_over_shared").value(r.faces_over_shared);
  j.key("nonmanifold_boundary").value(r.nonmanifold_boundary());
  j.key("boundary_euler").value(static_cast<long long>(r.boundary_euler));
  j.key("inverted").value(r.inverted);
  j.key("degenerate").value(r.degenerate);
  j.key("undefined").value(r.undefined);
  j.key("collapsed_edges").value(r.collapsed_edges);
  j.key("hexes").value(r.hexes);
  j.key("vertices").value(r.vertices);
  j.key("boundary_faces").value(r.boundary_faces);
  j.key("boundary_components").value(r.boundary_components);
  j.key("domain_boundary_euler").value(static_cast<long long>(r.domain_boundary_euler));
  j.key("domain_boundary_components").value(r.domain_boundary_components);
  j.key("nonmanifold_edges").value(r.nonmanifold_edges);
  j.key("nonmanifold_vertices").value(r.nonmanifold_vertices);
  j.key("orientation_conflicts").value(r.orientation_conflicts);
  j.key("interface_faces").value(r.interface_faces);
  j.key("patterns_2x2").value(r.patterns_2x2);
  j.key("patterns_3x3").value(r.patterns_3x3);
  j.key("coincident_pairs").value(r.coincident_pairs);
  j.key("unmatched_faces").value(r.unmatched_faces);
  j.key("chords").value(r.chords);
  j.key("kernel_refused").value(kernel_refused);
  // Faces as [hex, local face]; edges as [vertex, vertex].
  const auto vertex = [&](VertexId v) { j.value(static_cast<long long>(v.idx())); };
  const auto face = [&](HalfFaceId hf) { half_face(j, hf); };
  list(j, "hanging_node_list", r.hanging_node_list, list_max, vertex);
  list(j, "boundary_contact_list", r.boundary_contact_list, list_max, vertex);
  list(j, "dangling_chord_ends", r.dangling_chord_ends, list_max, face);
  list(j, "unmatched_list", r.unmatched_list, list_max, face);
  list(j, "over_shared_list", r.over_shared_list, list_max, face);
  list(j, "orientation_conflict_list", r.orientation_conflict_list, list_max, face);
  list(j, "nonmanifold_edge_list", r.nonmanifold_edge_list, list_max, [&](const std::array<VertexId, 2>& e) {
    j.begin_array().value(static_cast<long long>(e[0].idx())).value(static_cast<long long>(e[1].idx())).end_array();
  });
  list(j, "nonmanifold_vertex_list", r.nonmanifold_vertex_list, list_max, vertex);
  const auto hex = [&](HexId h) { j.value(static_cast<long long>(h.idx())); };
  list(j, "inverted_list", r.inverted_list, list_max, hex);
  list(j, "degenerate_list", r.degenerate_list, list_max, hex);
  list(j, "undefined_list", r.undefined_list, list_max, hex);
  list(j, "collapsed_edge_list", r.collapsed_edge_list, list_max, [&](const CollapsedEdge& e) {
    j.begin_array().value(static_cast<long long>(e.vertices[0].idx())).value(static_cast<long long>(e.vertices[1].idx()));
    j.value(static_cast<long long>(e.hex.idx())).end_array();
  });
  j.end_object();
}

std::string conformity_json(const ConformityReport& r, bool kernel_refused, std::size_t list_max) {
  Json j;
  conformity_record(j, r, kernel_refused, list_max);
  return j.str();
}

void sheet_fields(RecordWriter& j, std::uint32_t id, const Sheet& s) {
  j.key("id").value(id).key("edges").value(s.n_edges);
  j.key("faces").value(s.n_faces).key("hexes").value(s.n_hexes);
  j.key("closed").value(s.closed()).key("self_intersecting").value(s.self_intersecting);
  j.key("self_touching").value(s.self_touching).key("orientable").value(s.orientable);
  j.key("manifold").value(s.manifold).key("euler").value(static_cast<long long>(s.euler));
  j.key("boundary_loops").value(s.boundary_loops);
  j.key("genus");
  if (s.orientable) j.value(s.genus);
  else j.null().key("crosscaps").value(s.crosscaps);
}

void chord_fields(RecordWriter& j, std::uint32_t id, const Chord& c) {
  j.key("id").value(id).key("hexes").value(c.length);
  j.key("closed").value(c.closed).key("self_intersecting").value(c.self_intersecting);
  j.key("sheets").begin_array().value(c.sheets[0].idx()).value(c.sheets[1].idx()).end_array();
}

void quality_fields(RecordWriter& j, const QualityTable& t) {
  j.key("elements").value(t.elements).key("scored").value(t.scored).key("ave").value(t.ave).key("std").value(t.std);
  j.key("min").value(t.min).key("max").value(t.max).key("inverted").value(t.inverted);
  j.key("degenerate").value(t.degenerate).key("zero_length").value(t.zero_length).key("undefined").value(t.undefined);
  j.key("left_out").value(t.left_out());
}

void histogram_record(RecordWriter& j, const QualityHistogram& h) {
  const std::vector<std::int64_t> counts(h.counts.begin(), h.counts.end());
  j.begin_object().key("lo").value(h.lo).key("hi").value(h.hi).key("counts").integers(counts);
  j.key("below").value(h.below).key("above").value(h.above).end_object();
}

void dual_record(RecordWriter& j, const DualStructure& d, const EdgeValences& val) {
  std::size_t closed_sheets = 0, closed_chords = 0;
  for (const Sheet& s : d.sheets()) closed_sheets += s.closed() ? 1 : 0;
  for (const Chord& c : d.chords()) closed_chords += c.closed ? 1 : 0;
  j.begin_object();
  j.key("sheets").value(d.n_sheets()).key("chords").value(d.n_chords());
  j.key("closed_sheets").value(closed_sheets).key("closed_chords").value(closed_chords);
  j.key("singular_edges").value(val.singular.size());
  j.key("valence_histogram").begin_object();
  j.key("interior");
  histogram_json(j, val.interior_histogram);
  j.key("boundary");
  histogram_json(j, val.boundary_histogram);
  j.end_object();
  j.key("sheet_list").begin_array();
  for (std::uint32_t i = 0; i < d.n_sheets(); ++i) {
    j.begin_object();
    sheet_fields(j, i, d.sheet(SheetId(i)));
    j.end_object();
  }
  j.end_array();
  j.key("chord_list").begin_array();
  for (std::uint32_t i = 0; i < d.n_chords(); ++i) {
    j.begin_object();
    chord_fields(j, i, d.chord(ChordId(i)));
    j.end_object();
  }
  j.end_array();
  j.end_object();
}

std::string dual_json(const DualStructure& d, const EdgeValences& val) {
  Json j;
  dual_record(j, d, val);
  return j.str();
}

using namespace hexdual::templates;

namespace {

void id_list(RecordWriter& j, const std::vector<std::uint32_t>& v) {
  j.begin_array();
  for (std::uint32_t x : v) j.value(static_cast<long long>(x));
  j.end_array();
}

void cell_json(RecordWriter& j, const std::array<int, 3>& c) { j.begin_array().value(c[0]).value(c[1]).value(c[2]).end_array(); }

}  // namespace

std::string template_pattern_text(const TemplateReport& r) {
  if (r.pattern) return to_bits(*r.pattern);
  return format_coarse_edges(r.measured_edges);
}

namespace {

/// check-template's "signature": the dual's counts, per block side its quads, chord ends,
/// chords and sheets, and the sheet and chord lists (cut at `list_max`).
void template_signature_record(RecordWriter& j, const TemplateReport& r, std::size_t list_max) {
  j.begin_object();
  j.key("sheets").value(r.sheets);
  j.key("closed_sheets").value(r.closed_sheets);
  j.key("chords").value(r.chords);
  j.key("closed_chords").value(r.closed_chords);
  j.key("sides").begin_array();
  for (const auto& s : r.sides) {
    j.begin_object();
    j.key("side").value(side_name(s.side));
    j.key("quads").value(s.quads);
    j.key("chord_ends").value(s.quads);
    j.key("chords").value(s.chords);
    j.key("sheets");
    id_list(j, s.sheets);
    j.end_object();
  }
  j.end_array();
  j.key("sheet_list").begin_array();
  for (std::size_t i = 0; i < r.sheet_list.size() && i < list_max; ++i) {
    const auto& s = r.sheet_list[i];
    j.begin_object();
    j.key("id").value(static_cast<long long>(s.id));
    j.key("closed").value(!s.open);
    j.key("self_intersecting").value(s.self_intersecting);
    j.key("hexes").value(static_cast<long long>(s.hexes));
    j.key("sides").begin_array();
    for (int side : s.sides) j.value(side_name(side));
    j.end_array();
    j.end_object();
  }
  j.end_array();
  j.key("chord_list").begin_array();
  for (std::size_t i = 0; i < r.chord_list.size() && i < list_max; ++i) {
    const auto& c = r.chord_list[i];
    j.begin_object();
    j.key("id").value(static_cast<long long>(c.id));
    j.key("closed").value(c.closed);
    j.key("hexes").value(static_cast<long long>(c.length));
    j.key("ends").begin_array();
    if (!c.closed)
      for (int e : c.ends) j.value(r.geometry_checked ? side_name(e) : "unknown");
    j.end_array();
    j.end_object();
  }
  j.end_array();
  j.end_object();
}

/// check-template's "quality" object.
void template_quality_record(RecordWriter& j, const TemplateReport& r) {
  j.begin_object();
  j.key("elements").value(r.quality.elements);
  j.key("ave").value(r.quality.ave);
  j.key("std").value(r.quality.std);
  j.key("min").value(r.quality.min);
  j.key("max").value(r.quality.max);
  j.key("inverted").value(r.inverted.size());
  j.key("degenerate").value(r.flat.size() + r.zero_length.size());
  j.key("flat").value(r.flat.size());
  j.key("zero_length").value(r.zero_length.size());
  j.key("undefined").value(r.quality.undefined);
  j.end_object();
}

}  // namespace

void template_report_record(RecordWriter& j, const std::string& path, const TemplateReport& r, std::size_t list_max) {
  j.begin_object();
  j.key("file").value(path);
  j.key("valid").value(r.valid);
  j.key("reasons").begin_array();
  for (const auto& s : r.reasons) j.value(s);
  j.end_array();
  j.key("pattern");
  if (r.geometry_checked) j.value(template_pattern_text(r));
  else j.null();
  j.key("equivalent_to");
  if (r.equivalent_to.empty()) j.null();
  else j.value(r.equivalent_to);
  j.key("symmetry").value(r.symmetry);
  j.key("notes").begin_array();
  for (const auto& s : r.notes) j.value(s);
  j.end_array();
  j.key("kernel_ok").value(r.kernel_ok);
  j.key("geometry_checked").value(r.geometry_checked);
  j.key("missing_positions").value(r.missing_positions);
  j.key("block");
  cell_json(j, r.block);
  j.key("hexes").value(r.hexes);
  j.key("vertices").value(r.vertices);
  j.key("boundary_quads").value(r.boundary_quads);
  j.key("volume").value(r.volume);
  j.key("block_volume").value(r.block_volume);
  j.key("interior_boundary_faces").value(r.interior_boundary_faces.size());
  j.key("parity").begin_object();
  j.key("even").value(r.parity_even);
  j.key("block_boundary_quads").value(r.block_boundary_quads);
  j.key("figure_quads").value(r.figure_quads);
  j.key("faces_valid").value(r.faces_valid);
  j.end_object();
  j.key("conformity").begin_object();
  j.key("conforming").value(r.conformity.conforming);
  j.key("boundary_euler").value(static_cast<long long>(r.conformity.boundary_euler));
  j.key("boundary_components").value(r.conformity.boundary_components);
  j.key("nonmanifold_boundary").value(r.conformity.nonmanifold_boundary());
  j.key("hanging_nodes").value(r.conformity.hanging_nodes);
  j.key("dangling_chords").value(r.conformity.dangling_chords);
  j.key("faces_over_shared").value(r.conformity.faces_over_shared);
  j.key("orientation_conflicts").value(r.conformity.orientation_conflicts);
  j.end_object();
  j.key("faces").begin_array();
  for (const auto& f : r.faces) {
    j.begin_object();
    j.key("side").value(side_name(f.side));
    j.key("cell");
    cell_json(j, f.cell);
    j.key("split_edges").value(f.split_edges);
    j.key("pattern").value(std::string(to_string(f.pattern)));
    j.key("quads").value(f.quads);
    j.key("figure_a1").value(f.matches_figure);
    j.key("off_lattice_nodes").value(f.off_lattice_nodes);
    j.key("chords").value(f.chords);
    j.key("sheets");
    id_list(j, f.sheets);
    j.end_object();
  }
  j.end_array();
  j.key("signature");
  template_signature_record(j, r, list_max);
  j.key("quality");
  template_quality_record(j, r);
  j.key("inverted").begin_array();
  for (std::size_t i = 0; i < r.inverted.size() && i < list_max; ++i) j.value(static_cast<long long>(r.inverted[i].idx()));
  j.end_array();
  j.key("flat").begin_array();
  for (std::size_t i = 0; i < r.flat.size() && i < list_max; ++i) j.value(static_cast<long long>(r.flat[i].idx()));
  j.end_array();
  j.key("zero_length").begin_array();
  for (std::size_t i = 0; i < r.zero_length.size() && i < list_max; ++i) j.value(static_cast<long long>(r.zero_length[i].idx()));
  j.end_array();
  j.end_object();
}

std::string template_report_json(const std::string& path, const TemplateReport& r, std::size_t list_max) {
  Json j;
  template_report_record(j, path, r, list_max);
  return j.str();
}

void template_list_record(RecordWriter& j, std::span<const Template> lib) {
  j.begin_object().key("templates").begin_array();
  for (const auto& t : lib) {
    const QualityTable q = quality_table(t.mesh());
    j.begin_object();
    j.key("name").value(t.name);
    j.key("family").value(t.family);
    j.key("label").value(t.label);
    j.key("hexes").value(t.hexes.size());
    j.key("vertices").value(t.points.size());
    j.key("pattern").value(to_bits(t.pattern));
    j.key("min").value(q.min);
    j.key("ave").value(q.ave);
    j.key("std").value(q.std);
    j.key("max").value(q.max);
    j.key("directional_edges").begin_array();
    for (int e : t.directional_edges) j.value(e);
    j.end_array();
    j.key("directional_nodes").begin_array();
    for (int c : t.directional_nodes) j.value(c);
    j.end_array();
    j.key("sheets").value(t.sheets.size());
    j.end_object();
  }
  j.end_array().end_object();
}

std::string template_list_json(std::span<const Template> lib) {
  Json j;
  template_list_record(j, lib);
  return j.str();
}

void enumeration_record(RecordWriter& j, const Enumeration& en) {
  j.begin_object();
  j.key("masks").value(en.masks);
  j.key("valid_face_masks").value(en.valid_face_masks);
  j.key("valid_face_classes").value(en.valid_face_classes);
  j.key("odd_parity").value(en.odd_parity);
  j.key("acceptable").value(en.acceptable);
  j.key("filled").value(en.filled);
  j.key("classes").begin_array();
  for (const auto& c : en.classes) {
    j.begin_object();
    j.key("pattern").value(to_bits(SplitPattern(c.representative)));
    j.key("mask").value(static_cast<int>(c.representative));
    j.key("orbit").value(c.orbit_size);
    j.key("split_edges").value(c.split_edges);
    j.key("faces").begin_object();
    j.key("none").value(c.face_counts[0]);
    j.key("opposite").value(c.face_counts[1]);
    j.key("adjacent").value(c.face_counts[2]);
    j.key("all").value(c.face_counts[3]);
    j.end_object();
    j.key("boundary_quads").value(c.boundary_quads);
    j.key("parity").value(c.even ? "even" : "odd");
    j.key("acceptable").value(c.even && c.representative != 0);
    j.key("trace_loops").value(c.trace_loops);
    j.key("label").value(c.label);
    j.key("name").value(c.design_name);
    j.key("filled").value(c.filled);
    j.key("template").value(c.template_name);
    j.end_object();
  }
  j.end_array();
  j.end_object();
}

std::string enumeration_json(const Enumeration& en) {
  Json j;
  enumeration_record(j, en);
  return j.str();
}

namespace {

using namespace hexdual::refine;

constexpr const char* kAxis[3] = {"x", "y", "z"};

void zone_json(RecordWriter& j, const Zone& z) {
  j.begin_object().key("urz").value(z.urz.str()).key("order").value(order_name(z.order));
  if (!z.parts.empty()) {
    j.key("parts").begin_array();
    for (const CellBox& b : z.parts) j.value(b.str());
    j.end_array();
    if (z.concave_axis >= 0) j.key("concave_axis").value(kAxis[z.concave_axis]);
    else j.key("concave_axis").null();
    j.key("concave_edges").value(z.concave_edges);
    if (z.concave_axis < 0) j.key("three_concave_corners").value(z.three_concave_corners);
  }
  j.key("output_hexes").value(z.output_hexes).key("min_template_quality").value(z.min_template_quality);
  j.key("families").begin_array();
  for (const SheetFamily& f : z.families) {
    j.begin_object().key("axis").value(kAxis[f.axis]).key("rank").value(f.rank).key("region").value(f.region.str());
    j.key("grown").begin_array();
    for (int a = 0; a < 3; ++a)
      if (f.grown[static_cast<std::size_t>(a)]) j.value(kAxis[a]);
    j.end_array();
    j.key("pieces").value(f.pieces.size()).key("piece_planes").begin_array();
    for (int p : f.pieces) j.value(p);
    j.end_array();
    j.key("rows").begin_array();
    for (const Row& r : f.rows) {
      j.begin_object().key("plane").value(r.plane).key("on_domain_boundary").value(r.on_domain_boundary);
      j.key("closed").value(r.closed).key("faces").value(r.faces).key("nodes").value(r.nodes).end_object();
    }
    j.end_array();
    j.key("slab_cells").value(f.slab_cells).key("uturn_hexes").value(f.uturn_hexes).end_object();
  }
  j.end_array();
  j.key("orders_tried").begin_array();
  for (const Zone::Tried& t : z.tried) {
    j.begin_object().key("order").value(order_name(t.order));
    if (t.hexes == static_cast<std::size_t>(-1)) j.key("hexes").null();
    else j.key("hexes").value(t.hexes);
    j.key("min_template_quality").value(t.min_quality).end_object();
  }
  j.end_array().end_object();
}

void zones_json(RecordWriter& j, const RefinementPlan& p, Method method = Method::TwoRefinement) {
  j.key("zones").begin_array();
  for (const Zone& z : p.zones) {
    if (method == Method::TwoRefinement) zone_json(j, z);
    else j.begin_object().key("urz").value(z.urz.str()).end_object();
  }
  j.end_array();
}

void closure_json(RecordWriter& j, const ClosureReport& c) {
  j.begin_object().key("marked").value(c.marked).key("refined").value(c.refined).key("added").value(static_cast<long long>(c.added));
  j.key("steps").begin_array();
  for (const ClosureStep& s : c.steps)
    j.begin_object().key("rule").value(std::string(refine::rule_name(s.rule))).key("cells").value(static_cast<long long>(s.added)).key("detail").value(s.detail).end_object();
  j.end_array().end_object();
}

void template_counts_json(RecordWriter& j, const RefinementPlan& p) {
  const auto lib = templates::default_library();
  j.key("template_counts").begin_object();
  for (std::size_t i = 0; i < p.template_uses.size(); ++i)
    if (p.template_uses[i]) j.key(lib[i].name).value(p.template_uses[i]);
  const auto blocks = templates::block_library();
  for (std::size_t i = 0; i < p.block_uses.size(); ++i)
    if (p.block_uses[i]) j.key(blocks[i].name).value(p.block_uses[i]);
  j.end_object();
}

}  // namespace

void refine_record(RecordWriter& j, const refine::RefineResult& result, const std::optional<std::string>& output,
                        refine::Method method) {
  const std::span<const refine::IterationReport> iterations = result.iterations;
  j.begin_object().key("method").value(refine::method_name(method)).key("iterations").begin_array();
  for (const refine::IterationReport& it : iterations) {
    j.begin_object().key("elements").value(it.quality.elements).key("ave").value(it.quality.ave);
    j.key("std").value(it.quality.std).key("min").value(it.quality.min).key("max").value(it.quality.max);
    j.key("inverted").value(it.quality.inverted).key("degenerate").value(it.quality.degenerate).end_object();
  }
  j.end_array();
  long long added = 0;
  for (std::size_t i = 1; i < iterations.size(); ++i) added += iterations[i].closure.added;
  j.key("closure_added").value(added);
  j.key("levels").begin_array();
  for (std::size_t i = 1; i < iterations.size(); ++i) {
    const refine::IterationReport& it = iterations[i];
    j.begin_object().key("level").value(it.level).key("closure");
    closure_json(j, it.closure);
    zones_json(j, it.plan, method);
    j.key("concave_smoothing").begin_array();
    for (const refine::ZoneSmoothing& zs : it.concave_smoothing) {
      j.begin_object().key("zone").value(zs.zone).key("block_hexes").value(zs.block_hexes).key("hexes").value(zs.hexes);
      j.key("moved").value(zs.moved).key("min_before").value(zs.min_before).key("min_after").value(zs.min_after);
      j.key("invalid").value(zs.invalid).end_object();
    }
    j.end_array();
    template_counts_json(j, it.plan);
    j.key("check").begin_object().key("conforming").value(it.check.conforming).key("dangling_chords").value(it.check.dangling_chords);
    j.key("boundary_euler").value(static_cast<long long>(it.check.boundary_euler)).key("inverted").value(it.quality.inverted);
    j.key("degenerate").value(it.quality.degenerate).end_object();
    j.key("seconds").begin_object().key("plan").value(it.seconds_plan).key("instantiate").value(it.seconds_instantiate);
    j.key("check").value(it.seconds_check).end_object().end_object();
  }
  j.end_array();
  if (result.smoothing) {
    j.key("smooth").begin_object();
    json_smooth_members(j, *result.smoothing);
    j.end_object();
    const ConformityReport& c = result.smoothed_check;
    j.key("smoothed_check").begin_object().key("conforming").value(c.conforming).key("dangling_chords").value(c.dangling_chords);
    j.key("boundary_euler").value(static_cast<long long>(c.boundary_euler)).key("inverted").value(result.smoothing->after.inverted);
    j.key("degenerate").value(result.smoothing->after.degenerate).end_object();
  }
  j.key("output");
  if (output) j.value(*output);
  else j.null();
  j.end_object();
}

std::string refine_json(const refine::RefineResult& result, const std::optional<std::string>& output,
                        refine::Method method) {
  Json j;
  refine_record(j, result, output, method);
  return j.str();
}

void refine_plan_record(RecordWriter& j, const refine::PlanOnly& p) {
  j.begin_object().key("closure");
  closure_json(j, p.closure);
  j.key("closure_added").value(static_cast<long long>(p.closure.added));
  zones_json(j, p.plan);
  template_counts_json(j, p.plan);
  j.key("refined_hexes").value(p.plan.refined_hexes).key("output_hexes").value(p.plan.output_hexes);
  j.key("sound").value(p.problems.empty()).key("problems").begin_array();
  for (const refine::PlanProblem& q : p.problems)
    j.begin_object().key("rule").value(std::string(refine::rule_name(q.rule))).key("where").value(q.where).key("detail").value(q.detail).end_object();
  j.end_array();
  // Every level sized from the region specs (estimate_refinement).
  j.key("level_estimates").begin_array();
  for (std::size_t L = 0; L < p.estimate.refined.size(); ++L)
    j.begin_object()
        .key("level")
        .value(static_cast<long long>(L + 1))
        .key("refined")
        .value(static_cast<long long>(p.estimate.refined[L]))
        .key("hexes")
        .value(static_cast<long long>(p.estimate.hexes[L]))
        .end_object();
  j.end_array().key("peak_bytes_estimated").value(static_cast<long long>(p.estimate.bytes));
  j.end_object();
}

std::string refine_plan_json(const refine::PlanOnly& p) {
  Json j;
  refine_plan_record(j, p);
  return j.str();
}

}  // namespace hexdual::cli
