// Safe output: how every hexdual writer (write_mesh, the sheet exports, the templates)
// puts bytes at a path the user named.
//
// - A regular file, or a path that does not exist yet: the bytes go to a temporary file
//   beside it ("PATH.tmp-PID-N"), which is renamed over PATH once complete, so a failed
//   or interrupted write never leaves a half-written file; a replaced file keeps its
//   permission bits.
// - A symbolic link: followed to its target (a chain of links too, relative ones from
//   their own directory), and the target is written as above, its temporary file in the
//   target's directory; the link stays a link.
// - A FIFO, a character device (/dev/null, a terminal) and "-" (standard output): written
//   directly, never replaced by a regular file. Such an output cannot be rewound, so
//   formats that patch sizes in after the data (zlib-compressed VTU) refuse it
//   (seekable() is false).
// - A directory, a block device or a socket: refused with an Error naming the path.
// - SIGINT and SIGTERM while a temporary file exists: a handler removes every registered
//   temporary file (unlink only: async-signal-safe), restores the default action and
//   raises the signal again, so Ctrl-C and `timeout` leave nothing behind. The handler is
//   installed at the first temporary file for each of the two signals whose action is
//   the default one then (a program with its own handler, e.g. Python's SIGINT, keeps it;
//   Python raises KeyboardInterrupt after the write, whose file is then complete). Up to
//   64 temporary files at once are registered; beyond that a write works but an
//   interruption may leave its temporary file.
#pragma once

#include <string>
#include <string_view>

namespace hexdual {

/// One output being written. Write through fd(), then commit(); destroyed without
/// commit() (an exception), the target is left as it was and the temporary file removed.
class OutputFile {
 public:
  /// Resolves and opens the output; throws Error naming `path` when it cannot be written
  /// (empty path, a directory, a missing folder, no permission, a block device, a socket).
  explicit OutputFile(const std::string& path);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  [[nodiscard]] int fd() const { return fd_; }
  /// True when bytes already written can be overwritten (pwrite): temporary files, and a
  /// directly written device that can seek.
  [[nodiscard]] bool seekable() const { return seekable_; }
  /// True for FIFOs, character devices and standard output.
  [[nodiscard]] bool direct() const { return direct_; }
  /// The path as given, for messages.
  [[nodiscard]] const std::string& path() const { return path_; }
  /// The file the bytes go to: the temporary file, or the target itself when direct().
  /// For libraries that write only by path (Exodus II): they open this path themselves,
  /// and commit() renames it as for bytes written through fd().
  [[nodiscard]] const std::string& written_path() const { return tmp_.empty() ? target_ : tmp_; }
  /// Closes the output and renames the temporary file into place (Error naming the path
  /// if the last writes or the rename fail).
  void commit();

 private:
  void abandon() noexcept;
  std::string path_;     // as given
  std::string target_;   // after following links
  std::string tmp_;      // empty when direct
  int fd_ = -1;
  int slot_ = -1;        // in the signal handler's registry
  bool direct_ = false, seekable_ = true, close_fd_ = true;
};

/// Writes `bytes` to `path` as OutputFile does (all or nothing).
void write_output_file(const std::string& path, std::string_view bytes);

}  // namespace hexdual
