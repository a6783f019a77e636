// hexdual's report records, one place for the keys that scripts rely on
// (docs/guide/json.md). Each record is written through a RecordWriter (record_writer.hpp):
// the CLI's Json gives the --json text (the *_json functions below), the Python module's
// DictWriter the same record as a dict (tools/python/hexdual_py.hpp), so both front ends
// always agree. A *_record function writes one whole JSON object; a *_fields function
// writes the members of a record into an object the caller has begun (so that the caller
// may add its own: `quality --json` adds "skipped", Python's Dual.sheet() its aliases).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/orient.hpp"
#include "hexdual/core/quality.hpp"

#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/dual.hpp"

#include "hexdual/templates/checker.hpp"
#include "hexdual/templates/enumerate.hpp"
#include "hexdual/templates/template.hpp"

#include "hexdual/refine/refine.hpp"

#include "record_writer.hpp"

namespace hexdual::cli {

/// One sheet of `dual --json`'s sheet_list: id, edges, faces, hexes, closed,
/// self_intersecting, self_touching, orientable, manifold, euler, boundary_loops, genus
/// (null when non-orientable, and then crosscaps).
void sheet_fields(RecordWriter& w, std::uint32_t id, const Sheet& s);
/// One chord of `dual --json`'s chord_list: id, hexes (its length), closed,
/// self_intersecting, sheets ([the two sheets it lies in]).
void chord_fields(RecordWriter& w, std::uint32_t id, const Chord& c);
/// The quality table as `quality --json` begins it: elements, scored, ave, std, min, max,
/// inverted, degenerate, zero_length, undefined, left_out.
void quality_fields(RecordWriter& w, const QualityTable& t);
/// A histogram object: {lo, hi, counts: [...], below, above}.
void histogram_record(RecordWriter& w, const QualityHistogram& h);

/// `hexdual info --json`: counts, bounding box, structured block; for a node table also
/// complete_hexes and nodes_without_coordinates (`table` = those two numbers); side_sets
/// [{id, name, faces}] and node_sets [{id, name, vertices}] (counts); with `notes`, the
/// read's notes ("FILE: note") as "notes".
void info_record(RecordWriter& w, const HexMesh& mesh, std::optional<std::pair<std::size_t, std::size_t>> table,
                 const std::vector<std::string>* notes = nullptr);
[[nodiscard]] std::string info_json(const HexMesh& mesh, std::optional<std::pair<std::size_t, std::size_t>> table,
                                    const std::vector<std::string>* notes = nullptr);

/// `hexdual orient --json`: input, cells, flipped, components, component_list (first_cell,
/// cells, flipped, turned, volume; cut at `list_max` entries), output (null: none).
void orient_record(RecordWriter& w, const std::string& input, const OrientResult& r,
                   const std::optional<std::string>& output, std::size_t list_max);

/// What `hexdual check` checks for a file: check_conformity of the mesh (a node table for
/// ".txt"), or, when the kernel refuses the file for a face used three times or mirrored
/// neighbours, check_cells of its raw cells (second = true then).
[[nodiscard]] std::pair<ConformityReport, bool> check_file(const std::string& path);

/// `hexdual check --json`: the conformity report; id lists are cut at `list_max` entries.
/// kernel_refused: the file was checked as raw cells (check_cells) because the kernel
/// refused it.
void conformity_record(RecordWriter& w, const ConformityReport& r, bool kernel_refused, std::size_t list_max);
[[nodiscard]] std::string conformity_json(const ConformityReport& r, bool kernel_refused, std::size_t list_max);

/// `hexdual dual --json`: counts, valence histograms, and every sheet's and chord's record.
void dual_record(RecordWriter& w, const DualStructure& d, const EdgeValences& valences);
[[nodiscard]] std::string dual_json(const DualStructure& d, const EdgeValences& valences);

/// `hexdual dual --export-sheets DIR`: DIR/sheet_<id>.<ext> for every sheet, DIR/boundary.<ext>
/// and DIR/sheets.vtk (all sheets, cell data sheet_id); ext is obj, ply, off or vtk.
void export_sheets(const HexMesh& mesh, const DualStructure& d, const std::string& dir, const std::string& ext);

/// `hexdual check-template --json` for the file `path`; lists cut at `list_max` entries.
void template_report_record(RecordWriter& w, const std::string& path, const templates::TemplateReport& r,
                            std::size_t list_max);
[[nodiscard]] std::string template_report_json(const std::string& path, const templates::TemplateReport& r,
                                               std::size_t list_max);
/// The measured pattern in the --pattern syntax of the block: 12 bits for a 1x1x1 block,
/// else the split coarse edges "x@i,j,k;...".
[[nodiscard]] std::string template_pattern_text(const templates::TemplateReport& r);
/// `hexdual templates list --json`: every template with its quality on the unit cube.
void template_list_record(RecordWriter& w, std::span<const templates::Template> library);
[[nodiscard]] std::string template_list_json(std::span<const templates::Template> library);
/// `hexdual templates enumerate --json`: the Appendix A enumeration.
void enumeration_record(RecordWriter& w, const templates::Enumeration& en);
[[nodiscard]] std::string enumeration_json(const templates::Enumeration& en);

/// `hexdual refine --json`: the quality table per iteration ([0] the input), closure_added
/// (summed over the levels), and per level its closure, zones (URZ, family order, the
/// families' regions, pieces, rows, slabs and U-turns, the orders tried), template counts,
/// the dual/ check and the seconds per phase; `output` is the file written (null: none).
/// `method` is named; the baselines (3-refinement, pillowing) plan no sheet families, so
/// their zones are the refined boxes only.
/// With smoothing: "smooth" (as `hexdual smooth --json`: before, after, iterations, moved,
/// frozen, boundary) and "smoothed_check" (the dual/ check of the smoothed mesh).
void refine_record(RecordWriter& w, const refine::RefineResult& result, const std::optional<std::string>& output,
                   refine::Method method = refine::Method::TwoRefinement);
[[nodiscard]] std::string refine_json(const refine::RefineResult& result, const std::optional<std::string>& output,
                                      refine::Method method = refine::Method::TwoRefinement);
/// `hexdual refine --plan --json`: the first level's closure, zones and template counts,
/// refined and output hexes, and whether the plan is sound (its problems otherwise).
void refine_plan_record(RecordWriter& w, const refine::PlanOnly& plan);
[[nodiscard]] std::string refine_plan_json(const refine::PlanOnly& plan);

}  // namespace hexdual::cli
