// What every fuzz target shares: the input as a file (the readers take paths, as users
// call them), and the contract each target checks: a reader returns a valid result or
// throws hexdual::Error (ParseError, TopologyError) naming the problem. Any other
// exception escapes to libFuzzer and counts as a crash, as do sanitizer reports.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace hexdual::fuzz {

/// Writes the input to a file of this process named with `ext` (in /dev/shm when it
/// exists: no disk I/O per execution) and returns its path.
inline std::string input_file(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = dir + "/hexdual-fuzz-" + std::to_string(getpid()) + ext;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();
  if (size && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  return path;
}

/// Stops the run (a crash for libFuzzer) when a property the library promises fails.
inline void require(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace hexdual::fuzz
