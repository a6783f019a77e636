// check_pieces (check.hpp): the piece's lone faces on the domain boundary or matched with
// the ghosts' owners by global keys.
#include "hexdual/dist/check.hpp"

#include <algorithm>
#include <array>
#include <deque>

#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"

namespace hexdual::dist {

namespace {

using KeyQuad = std::array<std::uint64_t, 4>;

/// A face on the partition boundary, by its sorted keys (what is sent: 6 words).
struct SharedFace {
  KeyQuad keys;
  std::uint64_t cell, neighbour;
  auto operator<=>(const SharedFace&) const = default;
};
constexpr int kWords = 6;

std::string cell_text(const GridDims& d, std::uint64_t h) {
  const std::uint64_t nx = std::uint64_t(d[0]), ny = std::uint64_t(d[1]);
  return std::to_string(h % nx) + "," + std::to_string(h / nx % ny) + "," + std::to_string(h / (nx * ny));
}

std::string keys_text(const KeyQuad& k) {
  return "(keys " + std::to_string(k[0]) + " " + std::to_string(k[1]) + " " + std::to_string(k[2]) + " " + std::to_string(k[3]) + ")";
}

}  // namespace

PieceCheck check_pieces(MPI_Comm comm, const GridDims& dims, const HexMesh& piece, std::span<const std::uint64_t> keys,
                        std::span<const std::int32_t> source_cell, const CellPartition& partition, std::uint64_t scale) {
  if (keys.size() != piece.n_vertices())
    throw Error("dist: check_pieces: " + std::to_string(keys.size()) + " keys for a piece of " + std::to_string(piece.n_vertices()) +
                " points");
  return check_pieces(comm, dims, piece.cells(), keys, source_cell, partition, scale);
}

namespace {

/// check_pieces on keys of `scale` points per cell and axis; kHalf: scale is 2 (one
/// level's half lattice, the hot case: a node's offsets by two comparisons per axis).
template <bool kHalf>
PieceCheck check_cells(MPI_Comm comm, const GridDims& dims, std::span<const HexCell> cells, std::span<const std::uint64_t> keys,
                       std::span<const std::int32_t> source_cell, const CellPartition& partition, std::uint64_t scale) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  PieceCheck out;
  const std::string me = "rank " + std::to_string(rank);
  auto problem = [&](std::string text) {
    ++out.problem_count;
    if (out.problems.size() < kMaxProblems) out.problems.push_back(me + ": " + std::move(text));
  };
  if (source_cell.size() != cells.size())
    throw Error("dist: check_pieces: " + std::to_string(source_cell.size()) + " source cells for a piece of " +
                std::to_string(cells.size()) + " hexes");
  for (const HexCell& c : cells)
    for (std::uint32_t v : c)
      if (v >= keys.size())
        throw Error("dist: check_pieces: a hex uses point " + std::to_string(v) + " of a piece of " + std::to_string(keys.size()) +
                    " points");
  // The hexes of one input cell in one run, the runs in ascending cell order (make_piece's).
  std::vector<std::uint32_t> run_cell;
  std::vector<std::size_t> run_at{0};
  std::size_t next_owned = 0;
  for (std::size_t h = 0; h < cells.size(); ++h) {
    const auto c = static_cast<std::uint32_t>(source_cell[h]);
    if (run_cell.empty() || run_cell.back() != c) {
      if (!run_cell.empty() && (source_cell[h] < 0 || run_cell.back() > c))
        throw Error("dist: check_pieces: the hexes of a cell are not together, in ascending cell order (hex " + std::to_string(h) +
                    ")");
      while (next_owned < partition.owned.size() && partition.owned[next_owned] < c) ++next_owned;  // both ascending
      if (next_owned == partition.owned.size() || partition.owned[next_owned] != c)
        throw Error("dist: check_pieces: hex " + std::to_string(h) + " is of cell " + std::to_string(c) + ", not owned here");
      if (!run_cell.empty()) run_at.push_back(h);
      run_cell.push_back(c);
    }
  }
  run_at.push_back(cells.size());
  // Key strides of the lattice of `scale` points per cell and axis: key = x + sx (y + sy z).
  const std::int64_t S = kHalf ? 2 : static_cast<std::int64_t>(scale);
  const auto sx = S * dims[0] + 1, sxy = sx * (S * dims[1] + 1);
  // A node's offset along an axis from the cell's corner 0, its key's part `d` there over
  // the stride: two comparisons on the half lattice (the one-level path's hot loop), a
  // division on finer lattices; clamped to 0..S, the rest left in d for the x test.
  auto along = [&](std::int64_t& d, std::int64_t stride) {
    std::int64_t q = 0;
    if constexpr (kHalf) {
      q = d >= 2 * stride ? 2 : d >= stride ? 1 : 0;
    } else if (d >= 0) {
      q = std::min(d / stride, S);
    }
    d -= q * stride;
    return q;
  };
  const auto nx = std::uint32_t(dims[0]), nxy = std::uint32_t(dims[0]) * std::uint32_t(dims[1]);
  auto coords = [&](std::uint32_t h) { return std::array<std::int64_t, 3>{h % nx, h / nx % std::uint32_t(dims[1]), h / nxy}; };
  const std::span<const std::uint32_t> owned = partition.owned;
  // The position in `owned` of cell nh near owned[p] (none: owned.size()): ids are distinct
  // and ascending, so owned[p] + d is at most d places after p (before, for d < 0); the
  // search is over that window, not the whole list (a neighbour along x is 1 away).
  auto owned_near = [&](std::size_t p, std::uint32_t nh) {
    const auto at = owned.begin() + static_cast<std::ptrdiff_t>(p);
    const auto it = nh > owned[p] ? std::lower_bound(at + 1, at + 1 + std::min<std::ptrdiff_t>(nh - owned[p], owned.end() - at - 1), nh)
                                  : std::lower_bound(at - std::min<std::ptrdiff_t>(owned[p] - nh, at - owned.begin()), at, nh);
    return it != owned.end() && *it == nh ? std::size_t(it - owned.begin()) : owned.size();
  };

  // A face of cell h's hexes by its sorted keys, with where it lies in the cell: on the
  // cell face normal to `axis` at side `side` (plane = 2 axis + side), inside (-1) or with
  // a node outside the cell (-2). Each node's offset in its cell ({0,1,2} per axis) comes
  // from its key without a division: key - base = dx + sx dy + sxy dz.
  struct CellFace {
    KeyQuad keys;
    int plane;
    auto operator<=>(const CellFace&) const = default;
  };
  auto faces_of = [&](std::uint32_t h, std::size_t run, std::vector<CellFace>& faces) {
    faces.clear();
    const auto c = coords(h);
    const std::int64_t base = S * (c[0] + sx * c[1] + sxy * c[2]);  // the key of the cell's corner 0
    for (std::size_t x = run_at[run]; x < run_at[run + 1]; ++x)
      for (const auto& fc : hex::kFaceCorners) {
        CellFace f{};
        std::array<std::array<std::int64_t, 3>, 4> off{};
        bool inside = true;
        for (std::size_t i = 0; i < 4; ++i) {
          f.keys[i] = keys[cells[x][std::size_t(fc[i])]];
          std::int64_t d = static_cast<std::int64_t>(f.keys[i]) - base;
          const std::int64_t dz = along(d, sxy);
          const std::int64_t dy = along(d, sx);
          off[i] = {d, dy, dz};
          inside = inside && d >= 0 && d <= S;
        }
        f.plane = inside ? -1 : -2;
        for (int a = 0; a < 3 && f.plane == -1; ++a)
          for (int sd = 0; sd < 2 && f.plane == -1; ++sd)
            if (std::all_of(off.begin(), off.end(), [&](const auto& o) { return o[std::size_t(a)] == S * sd; })) f.plane = 2 * a + sd;
        std::sort(f.keys.begin(), f.keys.end());
        faces.push_back(f);
      }
    std::sort(faces.begin(), faces.end(), [](const CellFace& a, const CellFace& b) { return a.keys < b.keys; });
  };
  // The run of owned[p]'s hexes (none: run_cell.size()); when every owned cell has hexes
  // (make_piece's pieces: each cell makes one at least) the runs are the owned cells.
  const bool run_per_owned = run_cell.size() == owned.size();
  auto run_of = [&](std::size_t p) -> std::size_t {
    if (run_per_owned) return p;
    const auto it = std::lower_bound(run_cell.begin(), run_cell.end(), owned[p]);
    return it != run_cell.end() && *it == owned[p] ? std::size_t(it - run_cell.begin()) : run_cell.size();
  };

  // Per owned cell: its hexes' faces paired inside the cell; each lone face on a cell face
  // is on the domain boundary, or matched with the owned cell across (compared from the
  // cell below along each axis), or sent to the ghost's owner. An owned cell without hexes
  // (a test's broken piece) has no faces, so its neighbours' faces find no match.
  std::vector<std::vector<SharedFace>> to(static_cast<std::size_t>(ranks));
  std::vector<CellFace> faces, lone;
  std::array<std::vector<KeyQuad>, 6> on_plane;
  // The lone faces on a cell's upper cell faces whose cell across is owned, in visiting
  // order (by owned position, then plane), until that cell is visited: at most the cells
  // of one layer of the grid (the cell across along z is nx ny ids on).
  struct Upper {
    std::size_t at;  // the cell's position in owned
    int plane;
    KeyQuad keys;
  };
  std::deque<Upper> upper;
  // Per owned position from first_kept on: the index of its first entry in `upper`,
  // counting the `popped` entries dropped from its front.
  std::deque<std::size_t> upper_start;
  std::size_t first_kept = 0, popped = 0;
  for (std::size_t p = 0; p < owned.size(); ++p) {
    const std::uint32_t h = owned[p];
    while (first_kept < p && std::uint64_t{owned[first_kept]} + nxy < h) {  // every cell across visited
      for (; !upper.empty() && upper.front().at == first_kept; ++popped) upper.pop_front();
      upper_start.pop_front();
      ++first_kept;
    }
    upper_start.push_back(popped + upper.size());
    const std::size_t run = run_of(p);
    lone.clear();
    // Fast path, most cells of a local refinement: the cell's one hex with the cell's own
    // corners (keys) in VTK order, whose face f lies on cell face f, lone in the cell.
    bool whole = false;
    if (run < run_cell.size() && run_at[run + 1] - run_at[run] == 1) {
      const auto c = coords(h);
      const std::int64_t base = S * (c[0] + sx * c[1] + sxy * c[2]);
      const HexCell& hx = cells[run_at[run]];
      whole = true;
      for (std::size_t k = 0; k < 8 && whole; ++k) {
        const auto& d = hex::kCornerCoords[k];
        whole = keys[hx[k]] == static_cast<std::uint64_t>(base + S * (d[0] + sx * d[1] + sxy * d[2]));
      }
      for (std::size_t f = 0; f < 6 && whole; ++f) {
        CellFace cf{};
        for (std::size_t i = 0; i < 4; ++i) cf.keys[i] = keys[hx[std::size_t(hex::kFaceCorners[f][i])]];
        std::sort(cf.keys.begin(), cf.keys.end());
        cf.plane = static_cast<int>(f);  // kFaceCorners' order: x-, x+, y-, y+, z-, z+
        lone.push_back(cf);
      }
    }
    if (run < run_cell.size() && !whole) {
      faces_of(h, run, faces);
      for (std::size_t i = 0; i < faces.size();) {
        std::size_t j = i + 1;
        while (j < faces.size() && faces[j].keys == faces[i].keys) ++j;
        if (j - i == 2) {
          ++out.interior_faces;
        } else if (j - i > 2) {
          problem("face " + keys_text(faces[i].keys) + " of cell " + cell_text(dims, h) + " is a face of " + std::to_string(j - i) +
                  " hexes");
        } else {
          lone.push_back(faces[i]);
        }
        i = j;
      }
    }
    for (auto& v : on_plane) v.clear();
    for (const CellFace& f : lone) {
      if (f.plane == -2) {
        problem("face " + keys_text(f.keys) + " of cell " + cell_text(dims, h) + " has a node outside the cell");
      } else if (f.plane == -1) {
        problem("face " + keys_text(f.keys) + " of cell " + cell_text(dims, h) + " is open inside the cell");
      } else {
        on_plane[std::size_t(f.plane)].push_back(f.keys);
      }
    }
    const auto c = coords(h);
    for (int plane = 0; plane < 6; ++plane) {
      const int axis = plane / 2, side = plane % 2;
      std::array<std::int64_t, 3> n = c;
      n[std::size_t(axis)] += side ? 1 : -1;
      const std::vector<KeyQuad>& mine = on_plane[std::size_t(plane)];
      if (n[std::size_t(axis)] < 0 || n[std::size_t(axis)] >= dims[std::size_t(axis)]) {
        out.boundary_faces += mine.size();
        continue;
      }
      const std::uint32_t nh = grid_hex(dims, int(n[0]), int(n[1]), int(n[2]));
      if (const std::size_t np = owned_near(p, nh); np < owned.size()) {
        if (side == 1) {  // kept until the cell across compares them
          for (const KeyQuad& k : mine) upper.push_back({p, plane, k});
          continue;
        }
        // The cell below's faces on the shared cell face (kept when it was visited), against
        // this cell's: both sorted.
        const std::size_t from = upper_start[np - first_kept] - popped,
                          to_end = np + 1 - first_kept < upper_start.size() ? upper_start[np + 1 - first_kept] - popped : upper.size();
        auto b = upper.begin() + static_cast<std::ptrdiff_t>(from), b_end = upper.begin() + static_cast<std::ptrdiff_t>(to_end);
        while (b != b_end && b->plane != plane + 1) ++b;  // (its planes in order, at most three)
        b_end = b;
        while (b_end != upper.begin() + static_cast<std::ptrdiff_t>(to_end) && b_end->plane == plane + 1) ++b_end;
        std::size_t a = 0;
        while (a < mine.size() || b != b_end) {
          if (b == b_end || (a < mine.size() && mine[a] < b->keys)) {
            problem("face " + keys_text(mine[a]) + " of cell " + cell_text(dims, h) + " has no match in cell " + cell_text(dims, nh) +
                    " (" + me + ")");
            ++a;
          } else if (a == mine.size() || b->keys < mine[a]) {
            problem("face " + keys_text(b->keys) + " of cell " + cell_text(dims, nh) + " has no match in cell " + cell_text(dims, h) +
                    " (" + me + ")");
            ++b;
          } else {
            ++out.interior_faces;
            ++a, ++b;
          }
        }
        continue;
      }
      const auto g = std::lower_bound(partition.ghosts.begin(), partition.ghosts.end(), nh);
      if (g == partition.ghosts.end() || *g != nh) {
        if (!mine.empty()) problem("cell " + cell_text(dims, nh) + " next to owned cell " + cell_text(dims, h) + " is neither owned nor a ghost");
        continue;
      }
      for (const KeyQuad& k : mine)
        to[static_cast<std::size_t>(partition.ghost_owner[std::size_t(g - partition.ghosts.begin())])].push_back({k, h, nh});
    }
  }

  // Across ranks: the counts, then the faces, then each rank's own faces looked up in
  // what their neighbour sent.
  std::vector<int> send_count(static_cast<std::size_t>(ranks)), recv_count(static_cast<std::size_t>(ranks));
  std::vector<int> send_at(static_cast<std::size_t>(ranks) + 1, 0), recv_at(static_cast<std::size_t>(ranks) + 1, 0);
  for (std::size_t r = 0; r < to.size(); ++r) {
    std::sort(to[r].begin(), to[r].end());
    send_count[r] = static_cast<int>(to[r].size()) * kWords;
  }
  MPI_Alltoall(send_count.data(), 1, MPI_INT, recv_count.data(), 1, MPI_INT, comm);
  out.bytes_sent += static_cast<std::uint64_t>(ranks) * sizeof(int);
  for (std::size_t r = 0; r < to.size(); ++r) {
    send_at[r + 1] = send_at[r] + send_count[r];
    recv_at[r + 1] = recv_at[r] + recv_count[r];
  }
  std::vector<std::uint64_t> send(static_cast<std::size_t>(send_at.back())), recv(static_cast<std::size_t>(recv_at.back()));
  for (std::size_t r = 0; r < to.size(); ++r)
    for (std::size_t f = 0; f < to[r].size(); ++f) {
      std::uint64_t* w = send.data() + send_at[r] + kWords * static_cast<std::ptrdiff_t>(f);
      std::copy(to[r][f].keys.begin(), to[r][f].keys.end(), w);
      w[4] = to[r][f].cell;
      w[5] = to[r][f].neighbour;
    }
  MPI_Alltoallv(send.data(), send_count.data(), send_at.data(), MPI_UINT64_T, recv.data(), recv_count.data(), recv_at.data(),
                MPI_UINT64_T, comm);
  out.bytes_sent += send.size() * sizeof(std::uint64_t);
  for (std::size_t r = 0; r < to.size(); ++r) {
    std::vector<KeyQuad> theirs;
    for (int w = recv_at[r]; w < recv_at[r + 1]; w += kWords)
      theirs.push_back({recv[std::size_t(w)], recv[std::size_t(w) + 1], recv[std::size_t(w) + 2], recv[std::size_t(w) + 3]});
    std::sort(theirs.begin(), theirs.end());
    const std::string them = "rank " + std::to_string(r);
    for (std::size_t f = 0; f < to[r].size(); ++f) {
      const SharedFace& s = to[r][f];
      if (f > 0 && to[r][f - 1].keys == s.keys) {
        problem("face " + keys_text(s.keys) + " of cell " + cell_text(dims, s.cell) + " is met twice on the faces shared with " + them);
      } else if (std::binary_search(theirs.begin(), theirs.end(), s.keys)) {
        ++out.shared_faces;
      } else {
        problem("face " + keys_text(s.keys) + " of cell " + cell_text(dims, s.cell) + " has no match on " + them + " (cell " +
                cell_text(dims, s.neighbour) + ")");
      }
    }
  }
  MPI_Allreduce(&out.problem_count, &out.all_problems, 1, MPI_UINT64_T, MPI_SUM, comm);
  out.bytes_sent += sizeof(std::uint64_t);
  return out;
}

}  // namespace

PieceCheck check_pieces(MPI_Comm comm, const GridDims& dims, std::span<const HexCell> cells, std::span<const std::uint64_t> keys,
                        std::span<const std::int32_t> source_cell, const CellPartition& partition, std::uint64_t scale) {
  if (scale < 2 || (scale & (scale - 1)) != 0)
    throw Error("dist: check_pieces: key scale " + std::to_string(scale) + " is not a power of two >= 2");
  return scale == 2 ? check_cells<true>(comm, dims, cells, keys, source_cell, partition, scale)
                    : check_cells<false>(comm, dims, cells, keys, source_cell, partition, scale);
}

}  // namespace hexdual::dist
