// The memory budget (budget.hpp), safe output (output.hpp), the SIGBUS guard of mapped
// inputs and the message text helpers (error.hpp): issue 26's shared mechanisms, on
// values derived by hand.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../../core/src/io_common.hpp"
#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/output.hpp"

using namespace hexdual;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hexdual_budget_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Restores the default limit when a test leaves.
struct LimitGuard {
  ~LimitGuard() { set_memory_limit(0); }
};

}  // namespace

TEST_CASE("memory sizes parse and print in powers of 1024", "[core][budget]") {
  CHECK(parse_memory_size("6G") == std::uint64_t{6} << 30);
  CHECK(parse_memory_size("6GiB") == std::uint64_t{6} << 30);
  CHECK(parse_memory_size("6gb") == std::uint64_t{6} << 30);
  CHECK(parse_memory_size("1.5G") == std::uint64_t{3} << 29);
  CHECK(parse_memory_size("512M") == std::uint64_t{512} << 20);
  CHECK(parse_memory_size("100K") == 102400);
  CHECK(parse_memory_size("1048576") == 1048576);
  CHECK(parse_memory_size("2T") == std::uint64_t{2} << 40);
  for (const char* bad : {"", "G", "1.5.5", "-1", "0", "6 G", "6X", "1e9", "99999999999999999999T"}) {
    INFO(bad);
    CHECK_FALSE(parse_memory_size(bad).has_value());
  }
  CHECK(format_bytes(17) == "17 bytes");
  CHECK(format_bytes(1536) == "1.5 KiB");
  CHECK(format_bytes(std::uint64_t{6} << 30) == "6.0 GiB");
  CHECK(format_bytes(std::uint64_t{123} << 30) == "123 GiB");
  // 3/4 of physical memory, from sysconf.
  const auto phys = std::uint64_t(::sysconf(_SC_PHYS_PAGES)) * std::uint64_t(::sysconf(_SC_PAGESIZE));
  CHECK(default_memory_limit() == phys / 4 * 3);
}

TEST_CASE("the budget refuses a request past the limit with the figure, before allocating", "[core][budget]") {
  LimitGuard guard;
  set_memory_limit(std::uint64_t{1} << 20);
  CHECK(memory_limit() == std::uint64_t{1} << 20);
  try {
    check_memory(std::uint64_t{3} << 20, "three MiB of things");
    FAIL("not refused");
  } catch (const MemoryLimitError& e) {
    CHECK(e.needed() == std::uint64_t{3} << 20);
    CHECK(e.limit() == std::uint64_t{1} << 20);
    CHECK(std::string(e.what()) ==
          "three MiB of things, which need about 3.0 MiB; the limit is 1.0 MiB (--max-memory / HEXDUAL_MAX_MEMORY)");
  }
  // A 20^3 grid: 8000 hexes and 9261 points, 8000 x (320 + 12 + 32) + 9261 x (24 + 24)
  // = 3,356,528 bytes by budget.hpp's rates: refused at 1 MiB, built at 4 MiB.
  CHECK_THROWS_WITH(box_grid({20, 20, 20}, {1, 1, 1}), Catch::Contains("is 8000 hexes and 9261 points, which need about 3.2 MiB"));
  set_memory_limit(std::uint64_t{4} << 20);
  CHECK(box_grid({20, 20, 20}, {1, 1, 1}).n_hexes() == 8000);
  // A reader: the file declares its points; the budget counts them with the kernel.
  set_memory_limit(0);
  const fs::path d = scratch("reader");
  write_mesh(box_grid({20, 20, 20}, {1, 1, 1}), (d / "g.vtu").string());
  set_memory_limit(std::uint64_t{100} << 10);  // 9261 points x 24 bytes = 217 KiB
  CHECK_THROWS_WITH(read_mesh((d / "g.vtu").string()), Catch::Contains("the file declares 9261 points and 0 cells"));
  fs::remove_all(d);
}

TEST_CASE("readers size what the file holds, not what it declares", "[core][io][budget]") {
  LimitGuard guard;
  const fs::path d = scratch("declared");
  // Gmsh views are sized by the mesh, not by their rows: 12 views of 1024 components and
  // 0 rows on the 27 nodes of a 2x2x2 grid declare 12 x 1024 x 27 = 331,776 values, and
  // the grid's "ijk" 8 x 3 more: 331,800 (2.5 MiB as float64), checked once the file is
  // read, before any view is allocated.
  write_mesh(box_grid({2, 2, 2}, {2, 2, 2}), (d / "g.msh").string());
  {
    std::ofstream f(d / "g.msh", std::ios::app);
    for (int i = 0; i < 12; ++i) f << "$NodeData\n1\n\"v" << i << "\"\n1\n0.0\n3\n0\n1024\n0\n$EndNodeData\n";
  }
  set_memory_limit(std::uint64_t{2} << 20);
  CHECK_THROWS_WITH(read_mesh((d / "g.msh").string()),
                    Catch::Contains("the file declares 27 points and 8 cells with 331800 attribute values"));
  set_memory_limit(std::uint64_t{64} << 20);
  const HexMesh m = read_mesh((d / "g.msh").string());
  REQUIRE(m.vertex_attributes().find("v11") != nullptr);
  CHECK(m.vertex_attributes().find("v11")->size() == 27 * 1024);
  // A 100 kB ASCII VTU declaring 10^8 points: refused from the text left (3 x 10^8
  // values need at least 6 x 10^8 bytes, the file has 10^5), not after 2.4 GB are sized.
  std::string zeros;
  for (int i = 0; i < 30000; ++i) zeros += "0 ";
  std::ofstream(d / "p.vtu") << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\">\n"
                                "<UnstructuredGrid><Piece NumberOfPoints=\"100000000\" NumberOfCells=\"1\">\n<Points>"
                                "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
                             << zeros << std::string(40000, 'x')
                             << "</DataArray></Points></Piece></UnstructuredGrid></VTKFile>\n";
  CHECK_THROWS_WITH(read_mesh((d / "p.vtu").string()), Catch::Contains("300000000 values declared, but what is left of the file"));
  fs::remove_all(d);
}

TEST_CASE("a mapped file that shrinks under the reader is caught, not a SIGBUS", "[core][io][budget]") {
  const fs::path d = scratch("sigbus");
  const std::string path = (d / "big.vtk").string();
  const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  std::ofstream(path, std::ios::binary) << std::string(4 * page, 'x');
  const io::Input in = io::Input::open(path);
  REQUIRE(in.data().size() == 4 * page);
  CHECK_FALSE(in.changed());
  CHECK(in.data()[0] == 'x');
  REQUIRE(::truncate(path.c_str(), 10) == 0);  // another process shrinks it
  // The fourth page is past the new end: the guard maps zeros there and marks the input.
  CHECK(in.data()[3 * page + 5] == '\0');
  CHECK(in.changed());
  fs::remove_all(d);
}

TEST_CASE("safe output: links followed, temporary files never left, directories refused", "[core][output]") {
  const fs::path d = scratch("output");
  write_output_file((d / "a.txt").string(), "one");
  ::chmod((d / "a.txt").c_str(), 0640);
  write_output_file((d / "a.txt").string(), "two");  // replaced, permission bits kept
  struct stat st {};
  REQUIRE(::stat((d / "a.txt").c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0640);
  fs::create_directories(d / "sub");
  fs::create_symlink("sub/target.txt", d / "rel");   // a relative link to a new file
  fs::create_symlink(d / "rel", d / "chain");        // a link to a link
  write_output_file((d / "chain").string(), "three");
  CHECK(fs::is_symlink(d / "chain"));
  CHECK(fs::is_symlink(d / "rel"));
  std::ifstream t(d / "sub" / "target.txt");
  std::string got;
  t >> got;
  CHECK(got == "three");
  CHECK_THROWS_WITH(write_output_file((d / "sub").string(), "x"), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(write_output_file("", "x"), Catch::Contains("empty output path"));
  {
    // Abandoned (an exception in the writer): the target is untouched, no temporary left.
    OutputFile f((d / "a.txt").string());
    REQUIRE(::write(f.fd(), "partial", 7) == 7);
  }
  std::ifstream a(d / "a.txt");
  a >> got;
  CHECK(got == "two");
  for (const auto& e : fs::recursive_directory_iterator(d)) CHECK(e.path().string().find(".tmp-") == std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("user text in messages is one line, control characters escaped", "[core][errors]") {
  CHECK(escape_text("a\nb\tc\rd\\e") == "a\\nb\\tc\\rd\\\\e");
  CHECK(escape_text(std::string("x\x01y\x7f", 4)) == "x\\x01y\\x7f");
  CHECK(escape_text("caf\xc3\xa9") == "caf\xc3\xa9");         // valid UTF-8 kept
  CHECK(escape_text("\xc3(") == "\\xc3(");                     // a broken sequence escaped
  CHECK(escape_text(std::string(100, 'a'), 10) == "aaaaaaaaaa...");
  CHECK(quote("box:0-1\n,0") == "'box:0-1\\n,0'");
  CHECK(short_number(1e308) == "1e+308");
}
