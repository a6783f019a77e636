// refine_pvtu_cli.hpp: the .pvtu output of `hexdual refine`.
#include "refine_pvtu_cli.hpp"

#include <algorithm>
#include <cctype>
#include <iostream>

#include "validity_cli.hpp"
#include "hexdual/templates/library.hpp"
#ifdef HEXDUAL_HAVE_MPI
#include "hexdual/dist/refine_dist.hpp"
#endif

namespace hexdual::cli {

bool is_pvtu_path(const std::string& out) {
  if (out.size() < 5) return false;
  std::string e = out.substr(out.size() - 5);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ".pvtu";
}

void require_pvtu_support(const Args& args) {
#ifndef HEXDUAL_HAVE_MPI
  (void)args;
  throw UsageError("-o .pvtu: this hexdual was built without MPI and p4est (HEXDUAL_MPI), so it cannot write a parallel "
                   "VTU; build with libopenmpi-dev and libp4est-dev installed, or write one .vtu");
#else
  if (args.has("format")) throw UsageError("--format: a .pvtu output is a parallel VTU; its pieces are .vtu (no other format)");
#endif
}

#ifndef HEXDUAL_HAVE_MPI
int refine_pvtu(const Args& args, HexMesh, refine::RefineOptions, const std::string&, const std::string&) {
  require_pvtu_support(args);
  return 2;
}
int refine_pvtu(const Args& args, const GridDims&, const refine::CellCorners&, refine::RefineOptions, const std::string&) {
  require_pvtu_support(args);
  return 2;
}
#else
namespace {

/// Runs the distributed refinement (refine(options, piece options)) and prints the report on
/// rank 0; the exit status.
template <class Refine>
int run_pvtu(const Args& args, refine::RefineOptions options, const std::string& out, Refine&& refine) {
  const dist::MpiSession mpi(nullptr, nullptr);
  options.allow_invalid = args.has("allow-invalid");
  WriteOptions wo;
  wo.format = MeshFormat::Vtu;
  wo.binary = args.has("binary");
  const dist::DistRefineReport r = refine(options, wo);
  // Every rank's share for the report (rank 0 prints).
  std::vector<std::uint64_t> mine{r.points, r.partition.owned.size(), r.partition.ghosts.size(), r.peak_rss_bytes, r.bytes_sent,
                                  r.check.shared_faces, r.peak_rss_input, r.peak_rss_plan, r.peak_rss_partition, r.peak_rss_piece,
                                  r.peak_rss_instantiate};
  std::vector<std::uint64_t> all(mine.size() * static_cast<std::size_t>(r.ranks));
  MPI_Gather(mine.data(), static_cast<int>(mine.size()), MPI_UINT64_T, all.data(), static_cast<int>(mine.size()), MPI_UINT64_T, 0,
             MPI_COMM_WORLD);
  if (r.rank == 0) {
    auto column = [&](std::size_t k) {
      std::vector<std::int64_t> v;
      for (int q = 0; q < r.ranks; ++q) v.push_back(static_cast<std::int64_t>(all[static_cast<std::size_t>(q) * mine.size() + k]));
      return v;
    };
    std::vector<std::int64_t> hexes(r.hexes_per_rank.begin(), r.hexes_per_rank.end());
    const auto lib = templates::default_library();
    if (args.has("json")) {
      Json j;
      j.begin_object();
      j.key("ranks").value(r.ranks).key("hexes").value(static_cast<long long>(r.total_hexes));
      j.key("hexes_per_rank").integers(hexes).key("points_per_rank").integers(column(0));
      j.key("owned_cells").integers(column(1)).key("ghost_cells").integers(column(2));
      j.key("min_scaled_jacobian").value(r.min_scaled_jacobian).key("invalid").value(static_cast<long long>(r.invalid));
      j.key("closure_added").value(static_cast<long long>(r.closure.added));
      j.key("template_counts").begin_object();
      for (std::size_t i = 0; i < r.template_uses.size(); ++i)
        if (r.template_uses[i]) j.key(lib[i].name).value(r.template_uses[i]);
      j.end_object();
      j.key("shipped_octants").value(static_cast<long long>(r.partition.shipped));
      j.key("forest_octants").value(static_cast<long long>(r.partition.octants));
      j.key("shared_faces").integers(column(5));
      j.key("bytes_sent").integers(column(4)).key("peak_rss_bytes").integers(column(3));
      j.key("peak_rss_after").begin_object().key("input").integers(column(6)).key("plan").integers(column(7));
      j.key("partition").integers(column(8)).key("piece").integers(column(9)).key("instantiate").integers(column(10)).end_object();
      j.key("seconds").begin_object().key("plan").value(r.seconds_plan).key("partition").value(r.seconds_partition);
      j.key("instantiate").value(r.seconds_instantiate).key("check").value(r.seconds_check).key("write").value(r.seconds_write).key("total").value(r.seconds_total);
      j.end_object();
      j.key("output").value(out).key("pieces").begin_array();
      for (const std::string& p : r.pieces) j.value(p);
      j.end_array().end_object();
      std::cout << j.str() << '\n';
    } else {
      std::cout << "closure: " << r.closure.refined << " cells refined (" << (r.closure.added >= 0 ? "+" : "") << r.closure.added
                << " by closure)\n";
      std::cout << "partition (p4est, weighted by output hexes): " << r.ranks << " ranks, hexes per rank";
      for (std::int64_t h : hexes) std::cout << ' ' << h;
      std::cout << "\nlowest scaled Jacobian " << r.min_scaled_jacobian << ", " << r.invalid << " invalid hexes\n";
      std::cout << "wrote " << out << ": " << r.total_hexes << " hexes in " << r.pieces.size() << " pieces ("
                << r.seconds_total << " s)\n";
    }
  }
  return r.invalid > 0 ? kExitWroteInvalid : 0;
}

}  // namespace

int refine_pvtu(const Args& args, HexMesh grid, refine::RefineOptions options, const std::string& out, const std::string& what) {
  return run_pvtu(args, std::move(options), out, [&](const refine::RefineOptions& o, const WriteOptions& wo) {
    return dist::refine_to_pvtu(MPI_COMM_WORLD, std::move(grid), o, out, wo, what);
  });
}

int refine_pvtu(const Args& args, const GridDims& dims, const refine::CellCorners& corners, refine::RefineOptions options,
                const std::string& out) {
  return run_pvtu(args, std::move(options), out, [&](const refine::RefineOptions& o, const WriteOptions& wo) {
    return dist::refine_to_pvtu(MPI_COMM_WORLD, dims, corners, o, out, wo);
  });
}
#endif

}  // namespace hexdual::cli
