// The CLI's one rule for the formats of the files a command reads and writes:
//  * the mesh a command writes (-o OUT) is in the format --format names when it is given,
//    else in the one OUT's extension names (a FormatError, exit 2, when neither does), and
//    with a binary payload under --binary where the format has one (output_options);
//  * a MESH argument is read by read_any_mesh (core/node_table.hpp): a thesis node table
//    for ".txt", else any mesh format; the commands that write no mesh (info, dual) and
//    quality read it in the format --format names when it is given (input_format).
// So `hexdual refine ... -o out.dat --format vtu` writes VTU, and every command that
// writes a mesh accepts --format and --binary alike.
//  * under --orient (a flag of every command that reads a MESH) the file's cells are
//    oriented before the mesh is built (core/orient.hpp, as `hexdual orient` does): a file
//    that stores cells mirrored is then read, and stderr says how many cells were flipped.
#pragma once

#include <string>

#include "cli.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/orient.hpp"

#include <iostream>

/// The --format / --binary lines of the help of every command that writes a mesh.
#define HEXDUAL_OUTPUT_FORMAT_HELP                                                            \
  "--format NAME  OUT's format: vtk, vtu, mesh, msh2, msh4 (or msh), ovm, exodus (default:\n" \
  "               from OUT's extension)\n"                                                   \
  "--binary       a binary payload where the format has one\n"

/// The --orient line of the help of every command that reads a MESH.
#define HEXDUAL_ORIENT_HELP                                                                    \
  "--orient       mirror the cells MESH stores inside out before anything else (as hexdual\n"   \
  "               orient does: consistent across shared faces, outward); stderr says how\n"     \
  "               many were flipped\n"

namespace hexdual::cli {

/// The format --format names, or MeshFormat::Auto (from the file's extension). A
/// FormatError (exit 2) for a name that names none.
[[nodiscard]] inline MeshFormat format_option(const Args& args) {
  const auto f = args.get("format");
  return f ? format_from_name(*f) : MeshFormat::Auto;
}

/// How to write OUT: the format --format names, else OUT's extension's (resolved now, so
/// that a bad name fails before any work), binary under --binary.
[[nodiscard]] inline WriteOptions output_options(const Args& args, const std::string& out) {
  WriteOptions o;
  o.format = args.has("format") ? format_option(args) : format_from_path(out);
  o.binary = args.has("binary");
  return o;
}

/// The mesh file `path` in `format` (Auto: from its extension), under --orient oriented
/// on reading (read_mesh_oriented), saying on stderr "hexdual COMMAND: PATH: oriented on
/// reading: flipped N of M cells (K components)".
[[nodiscard]] inline HexMesh read_mesh_arg(const Args& args, const std::string& path, MeshFormat format,
                                           const std::string& command) {
  if (!args.has("orient")) return read_mesh(path, format);
  OrientResult r;
  HexMesh mesh = read_mesh_oriented(path, format, &r);
  std::cerr << "hexdual " << command << ": " << escape_text(path, 200) << ": oriented on reading: " << orient_summary(r)
            << '\n';
  return mesh;
}

/// The MESH argument: read_any_mesh(path, the --format given or Auto); under --orient a
/// mesh file is read by read_mesh_arg (a node table is oriented by its reader anyway).
[[nodiscard]] inline AnyMesh read_input(const Args& args, const std::string& path,
                                      const std::string& command = "MESH") {
  const MeshFormat format = format_option(args);
  if (!args.has("orient") || (format == MeshFormat::Auto && is_node_table_path(path))) return read_any_mesh(path, format);
  AnyMesh out;
  out.mesh = read_mesh_arg(args, path, format, command);
  return out;
}

}  // namespace hexdual::cli
