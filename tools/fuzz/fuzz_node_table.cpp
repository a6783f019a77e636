// Fuzz target: the thesis node/hex table reader (read_node_table), with the quality table
// over the hexes it reports complete.
#include "fuzz_input.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/quality.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hexdual;
  const std::string path = fuzz::input_file(data, size, ".txt");
  try {
    const NodeTable t = read_node_table(path);
    fuzz::require(t.complete.size() <= t.mesh.n_hexes());
    const QualityTable q = quality_table(t.mesh, t.complete);
    fuzz::require(q.elements + q.undefined == t.complete.size());
  } catch (const Error&) {
  }
  return 0;
}
