// The CLI's one rule for the formats of the files a command reads and writes:
//  * the mesh a command writes (-o OUT) is in the format --format names when it is given,
//    else in the one OUT's extension names (a FormatError, exit 2, when neither does), and
//    with a binary payload under --binary where the format has one (output_options);
//  * a MESH argument is read by read_any_mesh (core/node_table.hpp): a thesis node table
//    for ".txt", else any mesh format; the commands that write no mesh (info, dual) and
//    quality read it in the format --format names when it is given (input_format).
// So `hexdual refine ... -o out.dat --format vtu` writes VTU, and every command that
// writes a mesh accepts --format and --binary alike.
#pragma once

#include <string>

#include "cli.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"

/// The --format / --binary lines of the help of every command that writes a mesh.
#define HEXDUAL_OUTPUT_FORMAT_HELP                                                            \
  "--format NAME  OUT's format: vtk, vtu, mesh, msh2, msh4 (or msh), ovm, exodus (default:\n" \
  "               from OUT's extension)\n"                                                   \
  "--binary       a binary payload where the format has one\n"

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

/// The MESH argument: read_any_mesh(path, the --format given or Auto).
[[nodiscard]] inline AnyMesh read_input(const Args& args, const std::string& path) {
  return read_any_mesh(path, format_option(args));
}

}  // namespace hexdual::cli
