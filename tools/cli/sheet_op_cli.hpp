// Pieces shared by the sheet-operation commands (pillow, dice, extract-sheet, collapse-chord).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <functional>
#include <optional>
#include <string>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "side_set_cli.hpp"
#include "smooth_cli.hpp"
#include "validity_cli.hpp"
#include "hexdual/core/handles.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace hexdual::cli {

/// Runs a sheet operation. A refusal becomes an Error without the library's "op: "
/// prefix, since main() already names the command.
template <class F>
SheetOpResult run_sheet_op(F&& op) {
  try {
    return op();
  } catch (const SheetOpError& e) {
    const std::string m = e.what();
    const auto colon = m.find(": ");
    throw Error(colon == std::string::npos ? m : m.substr(colon + 2));
  }
}

/// What a sheet-operation command has settled before it reads the mesh: OUT and how to
/// write it (a bad output name fails before any work), and the library's options. The
/// library hands over what its local repair left (allow_invalid); the result is held to
/// validity_cli.hpp's rule by write_sheet_op_result, as every command's.
struct SheetOpOutput {
  std::string path;
  WriteOptions write;
  std::optional<SmoothOptions> smooth;  ///< --smooth asked (commands that take it)
};
[[nodiscard]] inline SheetOpOutput sheet_op_output(const Args& args, bool takes_smooth) {
  SheetOpOutput o;
  o.path = args.require("o");
  if (takes_smooth) {
    SmoothOptions so = parse_smooth_after_op(args);
    if (args.has("smooth")) o.smooth = so;
  }
  o.write = output_options(args, o.path);
  return o;
}

/// The tail every sheet-operation command shares, in this order: the result smoothed if
/// --smooth asked; the validity rule (refused naming the hexes, exit 1 with nothing
/// written; or written with --allow-invalid, status 3), with the library's doublet note
/// or, for a command that could have smoothed and did not, the hint that --smooth may
/// repair it; the side-set faces lost, warned; the mesh written. Returns the exit
/// status and the smoothing report (print_smoothed / json_smooth_members show it).
struct SheetOpWritten {
  int status = 0;
  std::optional<SmoothReport> smoothed;
};
[[nodiscard]] inline SheetOpWritten write_sheet_op_result(SheetOpResult& r, const HexMesh& input, const Args& args,
                                                           const std::string& command, const SheetOpOutput& out,
                                                           bool takes_smooth) {
  SheetOpWritten w;
  if (out.smooth) w.smoothed = smooth_with_progress(r.mesh, *out.smooth, out.path);
  const std::string hint = !r.doublet.empty() ? r.doublet : (w.smoothed || !takes_smooth) ? "" : "--smooth may repair it";
  w.status = check_before_write(r.mesh, args, command, hint);
  warn_side_set_losses(side_set_faces(input), r.mesh, command);
  write_mesh(r.mesh, out.path, out.write);
  return w;
}

/// The text line of a smoothed result, after the command's "wrote" line.
inline void print_smoothed(const std::optional<SmoothReport>& smoothed) {
  if (!smoothed) return;
  std::cout << "smoothed: " << smoothed->iterations << " iterations, " << smoothed->moved << " nodes moved; scaled Jacobian\n"
            << format_before_after(*smoothed);
}

/// The JSON member "smooth" of a smoothed result (none without --smooth).
inline void json_smoothed(RecordWriter& j, const std::optional<SmoothReport>& smoothed) {
  if (!smoothed) return;
  j.key("smooth").begin_object();
  json_smooth_members(j, *smoothed);
  j.end_object();
}

/// The one-sheet commands (dice, extract-sheet): `hexdual COMMAND MESH --sheet N -o OUT
/// [--format NAME] [--binary] [--allow-invalid] [--json] [--orient]`, run from the
/// arguments to the written result; `op(mesh, sheet, options)` is the library's operation,
/// `report(input, result, out, json)` prints what the command says (json: --json). Returns the exit status.
using OneSheetReport = std::function<void(const HexMesh& input, const SheetOpResult& r, const std::string& out,
                                          bool json)>;
template <class Op>
int run_one_sheet_command(int argc, char** argv, const char* help, const std::string& command, Op&& op,
                          const OneSheetReport& report);

/// Parses a non-negative id given as --`option` (`what` names it in the error).
inline std::uint32_t parse_id(const std::string& text, const std::string& option, const std::string& what) {
  char* end = nullptr;
  const long long n = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < 0 || n >= static_cast<long long>(kInvalidIndex))
    throw UsageError("--" + option + ": '" + text + "' is not a " + what + " id");
  return static_cast<std::uint32_t>(n);
}

/// Parses the value of --sheet.
inline SheetId parse_sheet_id(const std::string& text) { return SheetId(parse_id(text, "sheet", "sheet")); }

/// Parses the value of --chord.
inline ChordId parse_chord_id(const std::string& text) { return ChordId(parse_id(text, "chord", "chord")); }

template <class Op>
int run_one_sheet_command(int argc, char** argv, const char* help, const std::string& command, Op&& op,
                          const OneSheetReport& report) {
  const Args args(argc, argv, {"orient", "allow-invalid", "binary"});
  if (args.help()) return print_help(help);
  args.allow({"orient", "sheet", "o", "allow-invalid", "format", "binary"});
  if (args.positional().size() != 1) throw UsageError("expected one MESH");
  const SheetId sheet = parse_sheet_id(args.require("sheet"));
  const SheetOpOutput out = sheet_op_output(args, false);

  const HexMesh mesh = read_mesh_arg(args, args.positional()[0], MeshFormat::Auto, command);
  SheetOpOptions options;
  options.allow_invalid = true;  // the validity rule decides (write_sheet_op_result)
  SheetOpResult r = run_sheet_op([&] { return op(mesh, sheet, options); });
  const int status = write_sheet_op_result(r, mesh, args, command, out, false).status;
  report(mesh, r, out.path, args.has("json"));
  return status;
}

}  // namespace hexdual::cli
