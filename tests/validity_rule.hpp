// The validity rule of the commands that write meshes, checked end to end (README, "The
// command line"): a result with an invalid hex is refused (exit 1, nothing written, the
// count and the first hexes named) unless --allow-invalid, which writes it and exits 3;
// a valid result exits 0. The truth is counted on the written file by validity_truth,
// independently of the CLI's own decision.
#pragma once

#include <catch2/catch.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "hexdual/core/io.hpp"
#include "validity_truth.hpp"

namespace validity_rule {

/// "2 degenerate and 1 inverted hexes": the counts as validity_cli.hpp names them.
inline std::string counts_text(const validity_truth::Count& t) {
  std::vector<std::string> parts;
  if (t.degenerate) parts.push_back(std::to_string(t.degenerate) + " degenerate");
  if (t.inverted) parts.push_back(std::to_string(t.inverted) + " inverted");
  if (t.undefined) parts.push_back(std::to_string(t.undefined) + " undefined");
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  return s + (t.total() == 1 ? " hex" : " hexes");
}

/// The command line writing to `out`: "{out}" in `command` replaced by it, else "-o OUT" appended.
inline std::string with_output(const std::string& command, const std::filesystem::path& out) {
  const auto at = command.find("{out}");
  if (at == std::string::npos) return command + " -o " + out.string();
  return command.substr(0, at) + out.string() + command.substr(at + 5);
}

/// `command` (the hexdual arguments without -o) must make an invalid mesh: refused without
/// --allow-invalid, written with it (exit 3). Returns the independent count on the file
/// (read by `reader`: read_mesh unless the output is no mesh file, e.g. a .tmpl).
using Reader = std::function<hexdual::HexMesh(const std::string&)>;
inline hexdual::HexMesh read_any(const std::string& path) { return hexdual::read_mesh(path); }

inline validity_truth::Count expect_refused_then_written(const std::string& name, const std::string& command,
                                                         const std::filesystem::path& out,
                                                         const std::filesystem::path& dir, const Reader& reader = read_any) {
  INFO(command);
  std::filesystem::remove(out);
  const cli_test::Run refused = cli_test::run(with_output(command, out), dir);
  INFO(refused.out);
  CHECK(refused.code == 1);
  CHECK(cli_test::has(refused.out, "hexdual " + name + ": the result has "));
  CHECK(cli_test::has(refused.out, "nothing written (--allow-invalid writes it anyway"));
  CHECK_FALSE(std::filesystem::exists(out));
  const cli_test::Run written = cli_test::run(with_output(command, out) + " --allow-invalid", dir);
  INFO(written.out);
  CHECK(written.code == 3);
  REQUIRE(std::filesystem::exists(out));
  const validity_truth::Count truth = validity_truth::count(reader(out.string()));
  REQUIRE(truth.total() > 0);
  const std::string counts = counts_text(truth);
  CHECK(cli_test::has(refused.out, "the result has " + counts + " (first: " + std::to_string(truth.invalid[0]) + " "));
  CHECK(cli_test::has(written.out, "hexdual " + name + ": warning: writing a mesh with " + counts));
  return truth;
}

/// `command` must make a valid mesh: exit 0, written, no invalid hex in the file.
inline void expect_valid(const std::string& command, const std::filesystem::path& out, const std::filesystem::path& dir,
                         const Reader& reader = read_any) {
  INFO(command);
  std::filesystem::remove(out);
  const cli_test::Run r = cli_test::run(with_output(command, out), dir);
  INFO(r.out);
  CHECK(r.code == 0);
  REQUIRE(std::filesystem::exists(out));
  CHECK(validity_truth::count(reader(out.string())).total() == 0);
}

}  // namespace validity_rule
