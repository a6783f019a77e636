// The hexdual CLI's small framework: subcommand registry, argument parsing, JSON output.
//
// Each subcommand lives in its own cmd_*.cpp and registers itself with
// HEXDUAL_COMMAND; main.cpp dispatches. A command throws hexdual::Error (or
// UsageError) on bad input; main prints "hexdual NAME: message" and exits 1 (2 for usage).
#pragma once

#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hexdual/core/error.hpp"
#include "record_writer.hpp"

namespace hexdual::cli {

/// Wrong command-line usage (unknown option, missing value): exit code 2.
class UsageError : public Error {
 public:
  using Error::Error;
};

/// Parsed arguments: positionals, --key value options (repeatable), --flags.
class Args {
 public:
  /// `flags` lists the options that take no value (besides --help and --json).
  Args(int argc, char** argv, const std::vector<std::string>& flags);

  [[nodiscard]] bool help() const { return has("help"); }
  [[nodiscard]] bool has(const std::string& key) const { return options_.count(key) > 0; }
  /// The value of --key, or nullopt. Throws UsageError if given more than once.
  [[nodiscard]] std::optional<std::string> get(const std::string& key) const;
  [[nodiscard]] std::string require(const std::string& key) const;
  [[nodiscard]] std::vector<std::string> all(const std::string& key) const;
  [[nodiscard]] const std::vector<std::string>& positional() const { return positional_; }
  /// Throws UsageError naming the first option not in `known`.
  void allow(const std::vector<std::string>& known) const;

 private:
  std::multimap<std::string, std::string> options_;
  std::vector<std::string> positional_;
};

/// Parses "NXxNYxNZ" (or with ','), each >= 1.
std::vector<long> parse_dims(const std::string& text, std::size_t count, const std::string& what);
/// Parses a list of numbers separated by ','.
std::vector<double> parse_numbers(const std::string& text, const std::string& what);

/// Minimal streaming JSON writer: obj.key("x").value(3); arrays with begin_array(). The
/// CLI's form of every report record (record_writer.hpp): one line, no spaces, reals as
/// json_real() prints them.
class Json : public RecordWriter {
 public:
  using RecordWriter::value;
  Json& begin_object() override;
  Json& end_object() override;
  Json& begin_array() override;
  Json& end_array() override;
  Json& key(const std::string& k) override;
  Json& value(const std::string& s) override;
  Json& value(double d) override;
  Json& value(long long i) override;
  Json& value(bool b) override;
  Json& null() override;
  [[nodiscard]] const std::string& str() const { return out_; }

 private:
  void sep();
  void write_string(const std::string& s);
  std::string out_;
  std::vector<bool> first_{true};
  bool after_key_ = false;
};

/// A real as the JSON reports print it: 10 significant digits (printf's %.10g), "null"
/// when not finite (JSON has no NaN or infinity).
[[nodiscard]] std::string json_real(double d);

struct Command {
  std::string name;
  std::string summary;
  std::function<int(int argc, char** argv)> run;
};

/// The registry of subcommands, filled by HEXDUAL_COMMAND at static-init time.
std::vector<Command>& commands();

struct Registrar {
  Registrar(std::string name, std::string summary, std::function<int(int, char**)> run) {
    commands().push_back({std::move(name), std::move(summary), std::move(run)});
  }
};

#define HEXDUAL_CONCAT2(a, b) a##b
#define HEXDUAL_CONCAT(a, b) HEXDUAL_CONCAT2(a, b)
/// HEXDUAL_COMMAND("name", "one-line summary", function taking (int argc, char** argv))
#define HEXDUAL_COMMAND(name, summary, fn) \
  static const ::hexdual::cli::Registrar HEXDUAL_CONCAT(hexdual_registrar_, __LINE__)(name, summary, fn)

/// The notes of the meshes read so far by this command (RawMesh::notes, "FILE: note"),
/// each also printed once on stderr as it comes (unless --quiet).
std::vector<std::string>& read_notes();

/// Prints `text` (a command's help) to stdout and returns 0.
int print_help(const std::string& text);

/// The whole command line as main() gets it: the global options (--quiet, --max-memory
/// SIZE), the command, and its exit code (0, 1 bad input, 2 usage; messages on stderr).
int dispatch(int argc, char** argv);

}  // namespace hexdual::cli
