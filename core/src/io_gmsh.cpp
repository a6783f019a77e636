// Gmsh .msh reader (2.2 ASCII, 4.1 ASCII and binary, version detected from
// $MeshFormat) and writer (the same; binary 4.1 is what `gmsh -bin` writes).
//
// 4.1 stores nodes and elements in entity blocks: "$Nodes" holds per block the node
// tags, then their coordinates; "$Elements" per block (dim, entity, type, count) the
// element rows; "$Entities" gives each volume's physical tags. Node and element tags may
// be sparse and unordered: they are remapped to 0-based ids in order of appearance.
// Binary 4.1 (file type 1, data size 8): after "$MeshFormat" the int 1 tells the byte
// order; each section's numbers are then binary (int for dimensions, entity tags and
// element types, size_t for counts and node/element tags, double for coordinates), the
// section headers and $NodeData string/real/integer tags stay text, and data records
// are (int tag, doubles), as Gmsh's own reader (PViewDataGModelIO.cpp) and meshio read
// them. Element type 5 (8-node hexahedron) has VTK's node order. 4-node quads (type 3)
// become side sets (io_mixed.hpp), one per physical tag (the quad's elementary entity
// tag when it has none), named by $PhysicalNames; other 0-2D elements (points, lines,
// triangles, higher-order quads) are skipped and counted; other 3-D elements are
// refused with their counts, or dropped under --hexes-only. Side sets are written back
// as quads, one surface entity per set with the set's id as physical tag, and their
// names as $PhysicalNames. Points (type 15) of a physical group (2.2: a non-zero physical
// tag; 4.1: a point entity with a physical tag in $Entities) become node sets, one per
// physical tag, named by $PhysicalNames of dimension 0; other points are skipped and
// counted. Node sets are written back as points, one per member (4.1: one point entity
// each, the set's id as its physical tag), and their names as $PhysicalNames; a node set
// of id 0 or below is not written (Gmsh's physical tags are positive). Each hex gets its physical tag ("gmsh_physical", 0 if none) and elementary
// entity tag ("gmsh_entity"). $NodeData / $ElementData (latest time step per name)
// become attributes. Gmsh data is real-valued: an int32 attribute NAME is written as the
// view "NAME:int32", and a view so named whose values are all integers in the int32
// range reads back as the int32 attribute NAME (see io.hpp).
#include <algorithm>
#include <limits>
#include <map>
#include <unordered_map>

#include "io_common.hpp"
#include "io_mixed.hpp"

namespace hexdual::io {
namespace {

/// Nodes per element for the Gmsh types hexdual skips or reads (first and second order
/// and the common higher-order ones), or -1 if unknown.
int gmsh_nodes(std::int64_t type) {
  switch (type) {
    case 1: return 2;   case 2: return 3;   case 3: return 4;   case 4: return 4;   case 5: return 8;
    case 6: return 6;   case 7: return 5;   case 8: return 3;   case 9: return 6;   case 10: return 9;
    case 11: return 10; case 12: return 27; case 13: return 18; case 14: return 14; case 15: return 1;
    case 16: return 8;  case 17: return 20; case 18: return 15; case 19: return 13; case 20: return 9;
    case 21: return 10; case 22: return 12; case 23: return 15; case 24: return 15; case 25: return 21;
    case 26: return 4;  case 27: return 5;  case 28: return 6;  case 29: return 20; case 30: return 35;
    case 31: return 56; case 36: return 16; case 37: return 25; case 92: return 64; case 93: return 125;
    default: return -1;
  }
}

/// Dimension of a Gmsh element type (for 2.2, whose rows do not carry it), or -1.
int gmsh_dim(std::int64_t type) {
  switch (type) {
    case 15: return 0;
    case 1: case 8: case 26: case 27: case 28: return 1;
    case 2: case 3: case 9: case 10: case 16: case 20: case 21: case 22: case 23: case 24: case 25: case 36: case 37: return 2;
    case 4: case 5: case 6: case 7: case 11: case 12: case 13: case 14: case 17: case 18: case 19: case 29: case 30:
    case 31: case 92: case 93: return 3;
    default: return -1;
  }
}

/// Tag -> 0-based id: a direct table for tags below a bound (Gmsh numbers densely from
/// 1 as a rule), a hash map for the others.
class TagIndex {
 public:
  void reserve(std::uint64_t n) { dense_.assign(static_cast<std::size_t>(std::min<std::uint64_t>(2 * n + 16, std::uint64_t{1} << 31)), kInvalidIndex); }
  /// false if the tag is already there.
  bool add(std::int64_t tag, std::uint32_t id) {
    if (tag >= 0 && static_cast<std::uint64_t>(tag) < dense_.size()) {
      auto& d = dense_[static_cast<std::size_t>(tag)];
      if (d != kInvalidIndex) return false;
      d = id;
      return true;
    }
    return sparse_.emplace(tag, id).second;
  }
  [[nodiscard]] std::uint32_t find(std::int64_t tag) const {
    if (tag >= 0 && static_cast<std::uint64_t>(tag) < dense_.size()) return dense_[static_cast<std::size_t>(tag)];
    const auto it = sparse_.find(tag);
    return it == sparse_.end() ? kInvalidIndex : it->second;
  }

 private:
  std::vector<std::uint32_t> dense_;
  std::unordered_map<std::int64_t, std::uint32_t> sparse_;
};

constexpr std::string_view kIntSuffix = ":int32";

/// How MixedCells counts a Gmsh element type other than the hex (5) and the quad (3).
CellKind gmsh_kind(std::int64_t type) {
  switch (type) {
    case 15: return CellKind::Point;
    case 2: case 9: case 20: case 21: case 22: case 23: case 24: case 25: return CellKind::Triangle;
    case 4: case 11: case 29: case 30: case 31: return CellKind::Tetrahedron;
    case 6: case 13: case 18: return CellKind::Prism;
    case 7: case 14: case 19: return CellKind::Pyramid;
    default: break;
  }
  const int dim = gmsh_dim(type);
  return dim == 1 ? CellKind::Line : dim == 2 ? CellKind::Other2D : CellKind::Other3D;
}

class GmshReader {
 public:
  GmshReader(const std::string& path, const Input& in) : r_(path, in.data(), &in) {}

  RawMesh read() {
    r_.expect("$MeshFormat");
    const auto ver = r_.expect_token("version");
    double v = 0;
    if (!parse_double(ver, v)) r_.fail("bad $MeshFormat version '" + std::string(ver.substr(0, 20)) + "'");
    if (v >= 2.0 && v < 3.0) v4_ = false;
    else if (v >= 4.1 && v < 5.0) v4_ = true;
    else r_.fail("unsupported Gmsh version " + std::string(ver) + " (2.2 and 4.1 are supported)");
    const auto ftype = r_.next_int("file type");
    if (ftype != 0 && ftype != 1) r_.fail("unknown Gmsh file type " + std::to_string(ftype) + " (0 ASCII, 1 binary)");
    const auto dsize = r_.next_int("data size");
    if (ftype == 1) {
      if (!v4_) r_.fail("binary Gmsh 2.2 files are not supported (binary 4.1 is: gmsh -format msh41 -bin)");
      if (dsize != 8) r_.fail("binary Gmsh with data size " + std::to_string(dsize) + " is not supported (8: 64-bit size_t)");
      binary_ = true;
      r_.skip_to_next_line();
      const auto one = r_.bytes(4, "byte-order word");
      if (load<std::int32_t>(one.data(), false) == 1) big_ = false;
      else if (load<std::int32_t>(one.data(), true) == 1) big_ = true;
      else r_.fail("binary Gmsh byte-order word is not 1 in either byte order");
    }
    r_.expect("$EndMeshFormat");
    while (true) {
      const auto t = r_.next();
      if (t.empty()) break;
      if (t.empty() || t[0] != '$') r_.fail("expected a $Section, found '" + std::string(t.substr(0, 40)) + "'");
      const std::string sec(t.substr(1));
      if (sec == "Entities" && v4_) entities();
      else if (sec == "PhysicalNames") physical_names();
      else if (sec == "Nodes") v4_ ? nodes4() : nodes2();
      else if (sec == "Elements") v4_ ? elements4() : elements2();
      else if (sec == "NodeData") { data(true); continue; }
      else if (sec == "ElementData") { data(false); continue; }
      else {
        skip_section(sec);
        continue;
      }
      r_.expect("$End" + sec);
    }
    if (!have_nodes_) r_.fail_here("no $Nodes section");
    if (!have_elements_) r_.fail_here("no $Elements section");
    if (raw_.cells.empty()) r_.fail_here("no hexahedra (element type 5) in the file");
    raw_.cell_data.insert(raw_.cell_data.begin(), Attribute{keys::gmsh_entity.str(), 1, std::move(entity_)});
    raw_.cell_data.insert(raw_.cell_data.begin(), Attribute{keys::gmsh_physical.str(), 1, std::move(physical_)});
    build_views();
    for (const auto& [tag, name] : surface_names_) mixed_.name(tag, name);
    mixed_.finish(r_.file(), raw_);
    if (!raw_.node_sets.empty()) {
      for (NodeSet& set : raw_.node_sets)
        if (const auto n = point_names_.find(set.id); n != point_names_.end()) set.name = n->second;
      std::sort(raw_.node_sets.begin(), raw_.node_sets.end(), [](const NodeSet& a, const NodeSet& b) { return a.id < b.id; });
      normalise(raw_.node_sets);
      const std::size_t k = raw_.node_sets.size();
      raw_.notes.push_back(std::to_string(set_points_) + (set_points_ == 1 ? " point" : " points") + " became nodes of " +
                           std::to_string(k) + " node set" + (k == 1 ? "" : "s"));
    }
    return std::move(raw_);
  }

 private:
  void skip_section(const std::string& sec) {
    // Found as text, so that binary payloads are skipped too.
    const std::string end = "$End" + sec;
    const auto at = r_.data().find(end, r_.pos());
    if (at == std::string_view::npos) r_.fail("unexpected end of file inside $" + sec + " (no " + end + ")");
    r_.seek(at + end.size());
  }

  // ---- binary numbers ----
  template <class T>
  T bin(const char* what) {
    return load<T>(r_.bytes(sizeof(T), what).data(), big_);
  }
  std::int64_t bin_int(const char* what) { return bin<std::int32_t>(what); }
  std::uint64_t bin_size(const char* what) { return bin<std::uint64_t>(what); }
  /// A size_t tag, as the int64 the tag maps use (larger ones cannot be remapped).
  std::int64_t bin_tag(const char* what) {
    const auto v = bin<std::uint64_t>(what);
    if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      r_.fail(std::string(what) + " " + std::to_string(v) + " overflows a 64-bit integer");
    return static_cast<std::int64_t>(v);
  }
  // The same call in either encoding.
  std::int64_t int_(const char* what) { return binary_ ? bin_int(what) : r_.next_int(what); }
  std::uint64_t size_(const char* what) { return binary_ ? bin_size(what) : r_.next_count(what); }
  std::int64_t tag_(const char* what) { return binary_ ? bin_tag(what) : r_.next_int(what); }
  double double_(const char* what) { return binary_ ? bin<double>(what) : r_.next_double(what); }

  std::int32_t int32(std::int64_t v, const char* what) {
    if (v < std::numeric_limits<std::int32_t>::min() || v > std::numeric_limits<std::int32_t>::max())
      r_.fail(std::string(what) + " " + std::to_string(v) + " is out of the int32 range");
    return static_cast<std::int32_t>(v);
  }

  void entities() {
    if (binary_) r_.skip_to_next_line();
    std::uint64_t n[4];
    for (auto& k : n) k = size_("number of entities");
    for (int dim = 0; dim < 4; ++dim) {
      r_.check_fits(n[dim], 8, "entities");
      for (std::uint64_t i = 0; i < n[dim]; ++i) {
        const auto tag = int_("entity tag");
        for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) (void)double_("entity coordinate");
        const auto nphys = size_("number of physical tags");
        r_.check_fits(nphys, binary_ ? 4 : 2, "physical tags");
        std::int64_t first = 0;
        for (std::uint64_t p = 0; p < nphys; ++p) {
          const auto ph = int_("physical tag");
          if (p == 0) first = ph;
        }
        if (dim == 3) volume_physical_[tag] = int32(first, "physical tag");
        if (dim == 0 && nphys > 0) point_physical_[tag] = int32(first, "physical tag");
        if (dim == 2) surface_physical_[tag] = int32(first, "physical tag");
        if (dim > 0) {
          const auto nb = size_("number of bounding entities");
          r_.check_fits(nb, binary_ ? 4 : 2, "bounding entities");
          for (std::uint64_t b = 0; b < nb; ++b) (void)int_("bounding entity tag");
        }
      }
    }
  }

  /// $PhysicalNames (text in every form): n, then "dim tag \"name\"" lines; the names of
  /// surface groups name the side sets.
  void physical_names() {
    const auto n = r_.next_count("number of physical names");
    r_.check_fits(n, 6, "physical names");
    for (std::uint64_t i = 0; i < n; ++i) {
      const auto dim = r_.next_int("physical dimension");
      const auto tag = int32(r_.next_int("physical tag"), "physical tag");
      r_.skip_space();
      auto s = r_.rest_of_line();
      while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
      if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
      if (dim == 2) surface_names_[tag] = std::string(s);
      if (dim == 0) point_names_[tag] = std::string(s);
    }
  }

  /// A point (type 15) on node `tag` in the physical group `phys`: a member of node set `phys`.
  void add_point(std::int64_t tag, std::int32_t phys) {
    auto [it, fresh] = node_set_of_.try_emplace(phys, raw_.node_sets.size());
    if (fresh) raw_.node_sets.push_back(NodeSet{phys, {}, {}});
    raw_.node_sets[it->second].vertices.push_back(VertexId(node(tag)));
    ++set_points_;
  }

  /// A 4-node quad (type 3) of physical tag `phys` (0: none) in entity `ent`.
  void add_quad(std::int64_t elem_tag, const std::int64_t* tags, std::int64_t phys, std::int64_t ent) {
    std::array<std::uint32_t, 4> v;
    for (int k = 0; k < 4; ++k) v[static_cast<std::size_t>(k)] = node(tags[k]);
    mixed_.add_quad(v, int32(phys != 0 ? phys : ent, "physical tag"), static_cast<std::uint64_t>(elem_tag));
  }

  std::uint32_t add_node_tag(std::int64_t tag) {
    const auto id = static_cast<std::uint32_t>(n_nodes_++);
    if (!node_of_tag_.add(tag, id)) r_.fail("node tag " + std::to_string(tag) + " appears twice");
    return id;
  }

  std::uint32_t node(std::int64_t tag) {
    const auto id = node_of_tag_.find(tag);
    if (id == kInvalidIndex) r_.fail("element refers to node " + std::to_string(tag) + ", which is not defined");
    return id;
  }

  void nodes2() {
    if (have_nodes_) r_.fail("second $Nodes section");
    const auto n = r_.next_count("number of nodes");
    r_.check_points(n);
    r_.check_fits(n, 8, "nodes");
    reserve_memory(r_, n, 0, 0);  // the memory budget, with the kernel to come
    start_progress(n);
    resize_huge(raw_.points, n);
    node_of_tag_.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      add_node_tag(r_.next_int("node tag"));
      raw_.points[i] = {r_.next_coord(i), r_.next_coord(i), r_.next_coord(i)};
      tick(i);
    }
    have_nodes_ = true;
  }

  void nodes4() {
    if (have_nodes_) r_.fail("second $Nodes section");
    if (binary_) r_.skip_to_next_line();
    const auto blocks = size_("number of node blocks");
    const auto n = size_("number of nodes");
    (void)size_("min node tag");
    (void)size_("max node tag");
    r_.check_points(n);
    r_.check_fits(n, binary_ ? 32 : 8, "nodes");
    r_.check_fits(blocks, binary_ ? 20 : 8, "node blocks");
    reserve_memory(r_, n, 0, 0);
    start_progress(n);
    resize_huge(raw_.points, n);
    node_of_tag_.reserve(n);
    std::uint64_t have = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const auto dim = int_("entity dimension");
      (void)int_("entity tag");
      const auto parametric = int_("parametric flag");
      const auto count = size_("number of nodes in block");
      if (dim < 0 || dim > 3) r_.fail("bad entity dimension " + std::to_string(dim));
      if (count > n - have) r_.fail("node blocks hold more than the " + std::to_string(n) + " nodes announced");
      const auto first = static_cast<std::size_t>(have);
      for (std::uint64_t i = 0; i < count; ++i) add_node_tag(tag_("node tag"));
      const int extra = parametric ? static_cast<int>(dim) : 0;
      if (binary_) {
        const std::size_t per = 3 + static_cast<std::size_t>(extra);
        r_.check_fits(count, 8 * per, "node coordinates");
        const auto bytes = r_.bytes(8 * per * count, "node coordinates");
        for (std::uint64_t i = 0; i < count; ++i) {
          const char* p = bytes.data() + 8 * per * i;
          Vec3& q = raw_.points[first + i];
          q = {load<double>(p, big_), load<double>(p + 8, big_), load<double>(p + 16, big_)};
          if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
            r_.fail("point " + std::to_string(first + i) + " (node tag of block entry " + std::to_string(i) +
                    ") has a non-finite coordinate (binary, at byte offset " +
                    std::to_string(static_cast<std::size_t>(p - r_.data().data())) + ")");
        }
        r_.release();
      } else {
        for (std::uint64_t i = 0; i < count; ++i) {
          const std::size_t k = first + static_cast<std::size_t>(i);
          raw_.points[k] = {r_.next_coord(k), r_.next_coord(k), r_.next_coord(k)};
          for (int e = 0; e < extra; ++e) (void)r_.next_double("parametric coordinate");
          tick(k);
        }
      }
      if (progress_) progress_->advance(count);
      have += count;
    }
    if (have != n) r_.fail("$Nodes announces " + std::to_string(n) + " nodes, the blocks hold " + std::to_string(have));
    have_nodes_ = true;
  }

  void start_progress(std::uint64_t n) {
    // Progress in nodes and elements; a hex mesh has about as many of each.
    if (r_.data().size() >= kProgressBytes) progress_ = std::make_unique<Progress>("reading " + r_.file(), 2 * n);
  }
  void tick(std::uint64_t i) {
    if ((i & 4095) == 4095) {
      r_.release();
      if (progress_ && !binary_) progress_->advance(4096);
    }
  }

  void add_hex(std::int64_t elem_tag, const std::int64_t* tags, std::int32_t phys, std::int32_t ent) {
    HexCell c;
    for (int k = 0; k < 8; ++k) c[k] = node(tags[k]);
    if (!hex_of_tag_.add(elem_tag, static_cast<std::uint32_t>(raw_.cells.size())))
      r_.fail("element tag " + std::to_string(elem_tag) + " appears twice");
    if (raw_.cells.size() >= kMaxHexes) r_.check_hexes(raw_.cells.size() + 1);
    raw_.cells.push_back(c);
    physical_.push_back(phys);
    entity_.push_back(ent);
  }

  [[noreturn]] void refuse(std::int64_t type) {
    r_.fail("element type " + std::to_string(type) +
            (gmsh_dim(type) == 3 ? " is a 3-D element other than the 8-node hexahedron (type 5); hexdual reads hex-only meshes"
                                 : " is not a known Gmsh element type"));
  }

  void elements2() {
    if (!have_nodes_) r_.fail("$Elements before $Nodes");
    if (have_elements_) r_.fail("second $Elements section");
    const auto n = r_.next_count("number of elements");
    r_.check_fits(n, 8, "elements");
    reserve_memory(r_, 0, n, 0);  // every element counted as a hex: an upper bound
    hex_of_tag_.reserve(n);
    reserve_cells(n);
    for (std::uint64_t e = 0; e < n; ++e) {
      tick(e);
      const auto tag = r_.next_int("element tag");
      const auto type = r_.next_int("element type");
      const auto ntags = r_.next_count("number of tags");
      r_.check_fits(ntags, 2, "tags");
      std::int64_t t[2] = {0, 0};
      for (std::uint64_t k = 0; k < ntags; ++k) {
        const auto v = r_.next_int("tag");
        if (k < 2) t[k] = v;
      }
      const int dim = gmsh_dim(type);
      if (type == 5) {
        std::int64_t nodes[8];
        for (auto& x : nodes) x = r_.next_int("node tag");
        add_hex(tag, nodes, int32(t[0], "physical tag"), int32(t[1], "entity tag"));
      } else if (type == 3) {
        std::int64_t nodes[4];
        for (auto& x : nodes) x = r_.next_int("node tag");
        add_quad(tag, nodes, t[0], t[1]);
      } else if (type == 15 && t[0] != 0) {
        add_point(r_.next_int("node tag"), int32(t[0], "physical tag"));
      } else if (dim >= 0 && gmsh_nodes(type) >= 0) {
        for (int k = 0; k < gmsh_nodes(type); ++k) (void)r_.next_int("node tag");
        const CellKind kind = gmsh_kind(type);
        mixed_.count(kind, 1, mixed_.wants_line(kind) ? r_.token_line() : 0);
      } else {
        refuse(type);
      }
    }
    have_elements_ = true;
  }

  void reserve_cells(std::uint64_t n) {
    raw_.cells.reserve(static_cast<std::size_t>(n));
    advise_huge(raw_.cells.data(), static_cast<std::size_t>(n) * sizeof(HexCell));
    physical_.reserve(static_cast<std::size_t>(n));
    entity_.reserve(static_cast<std::size_t>(n));
  }

  void elements4() {
    if (!have_nodes_) r_.fail("$Elements before $Nodes");
    if (have_elements_) r_.fail("second $Elements section");
    if (binary_) r_.skip_to_next_line();
    const auto blocks = size_("number of element blocks");
    const auto n = size_("number of elements");
    (void)size_("min element tag");
    (void)size_("max element tag");
    r_.check_fits(n, binary_ ? 16 : 4, "elements");
    r_.check_fits(blocks, binary_ ? 20 : 8, "element blocks");
    reserve_memory(r_, 0, n, 0);
    hex_of_tag_.reserve(n);
    reserve_cells(n);
    std::uint64_t seen = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const auto dim = int_("entity dimension");
      const auto ent = int_("entity tag");
      const auto type = int_("element type");
      const auto count = size_("number of elements in block");
      if (count > n - seen) r_.fail("element blocks hold more than the " + std::to_string(n) + " elements announced");
      seen += count;
      if (dim < 0 || dim > 3) r_.fail("bad entity dimension " + std::to_string(dim));
      if (dim == 2 && type == 3) {
        const auto it = surface_physical_.find(ent);
        const std::int64_t phys = it == surface_physical_.end() ? 0 : it->second;
        if (binary_) {
          const auto bytes = r_.bytes(r_.product(count, 40, "element block size"), "quadrangles");
          for (std::uint64_t e = 0; e < count; ++e) {
            const char* p = bytes.data() + 40 * e;
            std::int64_t nodes[4];
            for (int k = 0; k < 4; ++k) nodes[k] = tag_value(load<std::uint64_t>(p + 8 * (k + 1), big_), "node tag");
            add_quad(tag_value(load<std::uint64_t>(p, big_), "element tag"), nodes, phys, ent);
          }
          continue;
        }
        for (std::uint64_t e = 0; e < count; ++e) {
          const auto tag = r_.next_int("element tag");
          std::int64_t nodes[4];
          for (auto& x : nodes) x = r_.next_int("node tag");
          add_quad(tag, nodes, phys, ent);
        }
        continue;
      }
      if (const auto pt = point_physical_.find(ent); dim == 0 && type == 15 && pt != point_physical_.end() && pt->second != 0) {
        for (std::uint64_t e = 0; e < count; ++e) {
          if (binary_) {
            const auto row = r_.bytes(16, "point element");
            add_point(tag_value(load<std::uint64_t>(row.data() + 8, big_), "node tag"), pt->second);
          } else {
            (void)r_.next_int("element tag");
            add_point(r_.next_int("node tag"), pt->second);
          }
        }
        continue;
      }
      if (dim < 3 || type != 5) {
        // Other blocks are skipped whatever their type (one element per row) and counted;
        // MixedCells refuses the 3-D ones.
        const int per = gmsh_nodes(type);
        if (dim == 3 && per < 0) refuse(type);
        // Counted by type, or by the block's dimension for a type of another dimension.
        const CellKind kind = gmsh_dim(type) == dim ? gmsh_kind(type)
                              : dim == 0            ? CellKind::Point
                              : dim == 1            ? CellKind::Line
                                                    : CellKind::Other2D;
        mixed_.count(kind, count, mixed_.wants_line(kind) ? r_.token_line() : 0);
        if (binary_) {
          if (per < 0) r_.fail("element type " + std::to_string(type) + " is not a known Gmsh element type (its size is unknown)");
          (void)r_.bytes(r_.product(count, 8 * static_cast<std::uint64_t>(per + 1), "element block size"), "element block");
          continue;
        }
        if (per < 0) {
          r_.check_fits(count, 2, "element rows");
          r_.skip_line();  // the rest of the block header
          for (std::uint64_t e = 0; e < count; ++e) (void)r_.rest_of_line();
          continue;
        }
        for (std::uint64_t e = 0; e < count; ++e)
          for (int k = 0; k <= per; ++k) (void)r_.next_int("element row value");
        continue;
      }
      const auto it = volume_physical_.find(ent);
      const std::int32_t phys = it == volume_physical_.end() ? 0 : it->second;
      const std::int32_t ent32 = int32(ent, "entity tag");
      if (binary_) {
        const auto bytes = r_.bytes(r_.product(count, 72, "element block size"), "hexahedra");
        for (std::uint64_t e = 0; e < count; ++e) {
          const char* p = bytes.data() + 72 * e;
          std::int64_t nodes[8];
          for (int k = 0; k < 8; ++k) nodes[k] = tag_value(load<std::uint64_t>(p + 8 * (k + 1), big_), "node tag");
          add_hex(tag_value(load<std::uint64_t>(p, big_), "element tag"), nodes, phys, ent32);
          if ((e & 4095) == 4095) {
            r_.release();
            if (progress_) progress_->advance(4096);
          }
        }
        continue;
      }
      for (std::uint64_t e = 0; e < count; ++e) {
        const auto tag = r_.next_int("element tag");
        std::int64_t nodes[8];
        for (auto& x : nodes) x = r_.next_int("node tag");
        add_hex(tag, nodes, phys, ent32);
        tick(e);
      }
    }
    if (seen != n) r_.fail("$Elements announces " + std::to_string(n) + " elements, the blocks hold " + std::to_string(seen));
    have_elements_ = true;
  }

  std::int64_t tag_value(std::uint64_t v, const char* what) {
    if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      r_.fail(std::string(what) + " " + std::to_string(v) + " overflows a 64-bit integer");
    return static_cast<std::int64_t>(v);
  }

  /// $NodeData / $ElementData: string tags (name), real tags, integer tags
  /// (time step, components, entity count[, partition]), then "tag value..." rows.
  void data(bool nodal) {
    const char* end = nodal ? "$EndNodeData" : "$EndElementData";
    if (!have_elements_ && !nodal) r_.fail("$ElementData before $Elements");
    if (!have_nodes_) r_.fail("data before $Nodes");
    const auto nstr = r_.next_count("number of string tags");
    r_.check_fits(nstr, 2, "string tags");
    std::string name = nodal ? "node_data" : "element_data";
    for (std::uint64_t i = 0; i < nstr; ++i) {
      r_.skip_space();
      auto s = r_.rest_of_line();
      while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
      if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
      if (i == 0 && !s.empty()) name = std::string(s);
    }
    const auto nreal = r_.next_count("number of real tags");
    r_.check_fits(nreal, 2, "real tags");
    for (std::uint64_t i = 0; i < nreal; ++i) (void)r_.next_double("real tag");
    const auto nint = r_.next_count("number of integer tags");
    r_.check_fits(nint, 2, "integer tags");
    std::int64_t it[3] = {0, 1, 0};
    for (std::uint64_t i = 0; i < nint; ++i) {
      const auto v = r_.next_int("integer tag");
      if (i < 3) it[i] = v;
    }
    const auto comps = it[1];
    const auto count = it[2];
    if (comps < 1 || comps > 1024) r_.fail("bad number of components " + std::to_string(comps));
    if (count < 0) r_.fail("negative entity count");
    r_.check_fits(static_cast<std::uint64_t>(count), binary_ ? 4 + 8 * static_cast<std::uint64_t>(comps) : 4, "data rows");
    // The rows are kept as they are (memory in proportion to the file); the views become
    // dense attributes (one value per node or hex and component) only after the whole file
    // is read, when what they all need is known and checked against the memory budget:
    // 12 views of 1024 components and 0 rows in a 13 MB file declared 10 GB.
    View view;
    view.name = name;
    view.nodal = nodal;
    view.components = static_cast<std::size_t>(comps);
    if (binary_) r_.skip_to_next_line();
    // Room for the rows the rest of the file can hold (a row takes at least 2 bytes a
    // number as text), so that they are not copied as the arrays grow.
    const auto ucomps = static_cast<std::uint64_t>(comps);
    const std::uint64_t fit = r_.remaining() / (binary_ ? 4 + 8 * ucomps : 2 * (ucomps + 1));
    const auto rows = static_cast<std::size_t>(std::min(static_cast<std::uint64_t>(count), fit));
    view.rows.reserve(rows);
    view.values.reserve(rows * static_cast<std::size_t>(comps));
    for (std::int64_t row = 0; row < count; ++row) {
      const auto tag = binary_ ? bin_int("entity tag") : r_.next_int("entity tag");
      std::size_t idx = kInvalidIndex;
      if (nodal) {
        idx = node_of_tag_.find(tag);
        if (idx == kInvalidIndex) r_.fail("$NodeData refers to node " + std::to_string(tag) + ", which is not defined");
      } else {
        // Data on skipped (non-hex) elements is dropped.
        idx = hex_of_tag_.find(tag);
      }
      if (idx != kInvalidIndex) view.rows.push_back(idx);
      for (std::int64_t k = 0; k < comps; ++k) {
        const double x = binary_ ? bin<double>("data value") : r_.next_double("data value");
        if (idx != kInvalidIndex) view.values.push_back(x);
      }
    }
    r_.expect(end);
    views_.push_back(std::move(view));
  }

  /// The views as attributes, in file order (a later view of the same final name replaces
  /// an earlier one), after the budget check of what the surviving ones need.
  void build_views() {
    struct Final {
      std::size_t view;
      std::string name;
      bool as_int;
    };
    std::vector<Final> finals;
    for (std::size_t i = 0; i < views_.size(); ++i) {
      const View& v = views_[i];
      // "NAME:int32" views of integers are int32 attributes named NAME (see the writer);
      // entities without a row are 0, an integer.
      bool as_int = v.name.size() > kIntSuffix.size() &&
                    v.name.compare(v.name.size() - kIntSuffix.size(), kIntSuffix.size(), kIntSuffix) == 0;
      for (std::size_t k = 0; as_int && k < v.values.size(); ++k) {
        const double d = v.values[k];
        as_int = d >= -2147483648.0 && d <= 2147483647.0 && d == std::floor(d);
      }
      std::string final_name = as_int ? v.name.substr(0, v.name.size() - kIntSuffix.size()) : v.name;
      std::erase_if(finals, [&](const Final& f) { return views_[f.view].nodal == v.nodal && f.name == final_name; });
      finals.push_back({i, std::move(final_name), as_int});
    }
    std::uint64_t total = 0;
    for (const Final& f : finals) {
      const View& v = views_[f.view];
      total = sat_add(total, sat_mul(v.nodal ? raw_.points.size() : raw_.cells.size(), v.components));
    }
    reserve_memory(r_, 0, 0, total);
    std::sort(finals.begin(), finals.end(), [](const Final& a, const Final& b) { return a.name < b.name; });
    for (const Final& f : finals) {
      View& v = views_[f.view];
      const std::size_t n = v.nodal ? raw_.points.size() : raw_.cells.size(), k = v.components;
      Attribute a;
      a.name = f.name;
      a.components = static_cast<int>(k);
      auto fill = [&](auto& dense) {
        using T = typename std::decay_t<decltype(dense)>::value_type;
        dense.assign(n * k, T{0});
        for (std::size_t r = 0; r < v.rows.size(); ++r)
          for (std::size_t c = 0; c < k; ++c) dense[v.rows[r] * k + c] = static_cast<T>(v.values[r * k + c]);
      };
      if (f.as_int) {
        AttributeValues<std::int32_t> iv;
        fill(iv);
        a.values = std::move(iv);
      } else {
        AttributeValues<double> dv;
        fill(dv);
        a.values = std::move(dv);
      }
      v.rows = {};
      v.values = {};
      (v.nodal ? raw_.point_data : raw_.cell_data).push_back(std::move(a));
    }
  }

  Reader r_;
  RawMesh raw_;
  std::unique_ptr<Progress> progress_;
  bool v4_ = false, binary_ = false, big_ = false, have_nodes_ = false, have_elements_ = false;
  std::size_t n_nodes_ = 0;
  TagIndex node_of_tag_, hex_of_tag_;
  std::unordered_map<std::int64_t, std::int32_t> volume_physical_, surface_physical_;
  std::map<std::int32_t, std::string> surface_names_;
  // Node sets: the physical tag of each point entity (4.1), the names of point groups,
  // the index in raw_.node_sets of each id, and the points read into them.
  std::unordered_map<std::int64_t, std::int32_t> point_physical_;
  std::map<std::int32_t, std::string> point_names_;
  std::map<std::int32_t, std::size_t> node_set_of_;
  std::uint64_t set_points_ = 0;
  MixedCells mixed_{"element"};
  AttributeValues<std::int32_t> physical_, entity_;
  struct View {
    std::string name;  // as in the file
    bool nodal = true;
    std::size_t components = 1;
    std::vector<std::size_t> rows;  // node or hex index of each row kept
    std::vector<double> values;     // components per row
  };
  std::vector<View> views_;
};

const AttributeValues<std::int32_t>* int_attr(const AttributeSet& set, const char* name) {
  const Attribute* a = set.find(name);
  if (!a || !a->is_int() || a->components != 1) return nullptr;
  return &std::get<AttributeValues<std::int32_t>>(a->values);
}

constexpr bool kNativeBig = std::endian::native == std::endian::big;

/// `pad` rows of zeros follow (the side-set quads, tags n+1.., so that the views cover
/// every element, as meshio expects; hexdual's reader drops data on non-hex elements).
void write_data(Sink& out, const AttributeSet& set, bool nodal, std::size_t n, bool binary, std::size_t pad = 0) {
  for (const Attribute& a : set.all()) {
    if (a.name == keys::gmsh_physical.name || a.name == keys::gmsh_entity.name) continue;
    // Gmsh views hold scalars, vectors or tensors only.
    if (a.components != 1 && a.components != 3 && a.components != 9) continue;
    out << (nodal ? "$NodeData\n" : "$ElementData\n") << "1\n\"";
    for (char c : a.name) out << (c == '"' || c == '\n' ? '_' : c);
    if (a.is_int()) out << kIntSuffix;
    out << "\"\n1\n0\n3\n0\n" << static_cast<std::int64_t>(a.components) << '\n' << static_cast<std::uint64_t>(n + pad) << '\n';
    const auto k = static_cast<std::size_t>(a.components);
    std::visit(
        [&](const auto& v) {
          for (std::size_t i = 0; i < n; ++i) {
            if (binary) {
              out.put<std::int32_t>(static_cast<std::int32_t>(i + 1), kNativeBig);
              for (std::size_t j = 0; j < k; ++j) out.put<double>(static_cast<double>(v[i * k + j]), kNativeBig);
              continue;
            }
            out << static_cast<std::uint64_t>(i + 1);
            for (std::size_t j = 0; j < k; ++j) out << ' ' << static_cast<double>(v[i * k + j]);
            out << '\n';
          }
        },
        a.values);
    for (std::size_t i = n; i < n + pad; ++i) {
      if (binary) {
        out.put<std::int32_t>(static_cast<std::int32_t>(i + 1), kNativeBig);
        for (std::size_t j = 0; j < k; ++j) out.put<double>(0.0, kNativeBig);
        continue;
      }
      out << static_cast<std::uint64_t>(i + 1);
      for (std::size_t j = 0; j < k; ++j) out << " 0";
      out << '\n';
    }
    if (binary) out << '\n';
    out << (nodal ? "$EndNodeData\n" : "$EndElementData\n");
  }
}

}  // namespace

RawMesh read_gmsh(const std::string& path, const Input& in) { return GmshReader(path, in).read(); }

namespace {

/// The volume entities of a mesh written as Gmsh: one per (gmsh_entity, gmsh_physical)
/// pair of its hexes (entity 1, physical 0 without those attributes). The entity tags are
/// kept if each is positive and carries one physical tag; otherwise the pairs are
/// numbered 1..k in their order.
struct GmshEntities {
  std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> tag_of_pair;
  bool one_entity = true;       ///< the common case: no per-hex table
  std::int32_t only_tag = 1;
  std::vector<std::int32_t> hex_tag;
  const AttributeValues<std::int32_t>* phys_attr = nullptr;
  [[nodiscard]] std::int32_t phys(std::size_t h) const { return phys_attr ? (*phys_attr)[h] : 0; }
  [[nodiscard]] std::int32_t tag_of(std::size_t h) const { return one_entity ? only_tag : hex_tag[h]; }
};

GmshEntities gmsh_entities(const HexMesh& mesh) {
  const std::size_t nh = mesh.n_hexes();
  GmshEntities t;
  t.phys_attr = int_attr(mesh.hex_attributes(), keys::gmsh_physical.name);
  const auto* ent_attr = int_attr(mesh.hex_attributes(), keys::gmsh_entity.name);
  const auto ent = [&](std::size_t h) { return ent_attr ? (*ent_attr)[h] : 1; };
  std::map<std::int32_t, std::int32_t> phys_of_entity;
  bool keep = true;
  for (std::size_t h = 0; h < nh; ++h) {
    const auto key = std::make_pair(ent(h), t.phys(h));
    if (t.tag_of_pair.emplace(key, 0).second) {
      if (key.first <= 0 || !phys_of_entity.emplace(key.first, key.second).second) keep = false;
    }
  }
  std::int32_t next = 1;
  for (auto& [key, tag] : t.tag_of_pair) tag = keep ? key.first : next++;
  t.one_entity = t.tag_of_pair.size() <= 1;
  t.only_tag = t.tag_of_pair.empty() ? 1 : t.tag_of_pair.begin()->second;
  if (!t.one_entity) {
    t.hex_tag.resize(nh);
    for (std::size_t h = 0; h < nh; ++h) t.hex_tag[h] = t.tag_of_pair[{ent(h), t.phys(h)}];
  }
  return t;
}

/// The node sets Gmsh can carry: those of a positive id (a physical tag), each member a
/// point element.
std::vector<const NodeSet*> gmsh_node_sets(const HexMesh& mesh) {
  std::vector<const NodeSet*> out;
  for (const NodeSet& s : mesh.node_sets())
    if (s.id > 0) out.push_back(&s);
  return out;
}
std::size_t point_count(const std::vector<const NodeSet*>& sets) {
  std::size_t n = 0;
  for (const NodeSet* s : sets) n += s->vertices.size();
  return n;
}

/// $Nodes and $Elements in Gmsh 2.2's form (ASCII): every element with its physical and
/// entity tags; the node sets' points after the hexes and quads.
void write_gmsh22_body(const HexMesh& mesh, Sink& out, const GmshEntities& t, const std::vector<SideQuad>& quads,
                       const std::vector<const NodeSet*>& node_sets) {
  const std::size_t nh = mesh.n_hexes(), nv = mesh.n_vertices();
  const auto phys = [&](std::size_t h) { return t.phys(h); };
  const auto tag_of = [&](std::size_t h) { return t.tag_of(h); };
  out << "$Nodes\n" << static_cast<std::uint64_t>(nv) << '\n';
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec3& p = mesh.points()[i];
    out << static_cast<std::uint64_t>(i + 1) << ' ' << p.x << ' ' << p.y << ' ' << p.z << '\n';
  }
  out << "$EndNodes\n$Elements\n" << static_cast<std::uint64_t>(nh + quads.size() + point_count(node_sets)) << '\n';
  for (std::size_t h = 0; h < nh; ++h) {
    out << static_cast<std::uint64_t>(h + 1) << " 5 2 " << phys(h) << ' ' << tag_of(h);
    for (auto v : mesh.cells()[h]) out << ' ' << v + 1;
    out << '\n';
  }
  // The side sets' quads: the set's id as physical and elementary tag.
  for (std::size_t q = 0; q < quads.size(); ++q) {
    out << static_cast<std::uint64_t>(nh + q + 1) << " 3 2 " << quads[q].id << ' ' << quads[q].id;
    for (auto v : quads[q].v) out << ' ' << v + 1;
    out << '\n';
  }
  // The node sets' points: the set's id as physical and elementary tag.
  std::uint64_t tag = nh + quads.size();
  for (const NodeSet* s : node_sets)
    for (const VertexId v : s->vertices) out << ++tag << " 15 2 " << s->id << ' ' << s->id << ' ' << v.value + 1 << '\n';
  out << "$EndElements\n";
}

/// $Entities, $Nodes and $Elements in Gmsh 4.1's form (ASCII, or binary as `gmsh -bin`
/// writes it): the volume entities with their boxes and physical tags, all nodes in one
/// block, one element block per run of consecutive hexes of one entity (the hex order
/// kept).
void write_gmsh41_body(const HexMesh& mesh, Sink& out, bool binary, const GmshEntities& t,
                       const std::vector<SideQuad>& quads, const std::vector<const NodeSet*>& node_sets) {
  const std::size_t np = point_count(node_sets);
  const std::size_t nh = mesh.n_hexes(), nv = mesh.n_vertices(), nq = quads.size();
  // One surface entity per side set (tags 1..k, its id as physical tag), and its box.
  const auto& sets = mesh.side_sets();
  std::vector<BoundingBox> surface_box(sets.size());
  {
    std::size_t q = 0;
    for (std::size_t i = 0; i < sets.size(); ++i)
      for (std::size_t k = 0; k < sets[i].faces.size(); ++k, ++q)
        for (auto v : quads[q].v) surface_box[i].add(mesh.points()[v]);
  }
  const bool one_entity = t.one_entity;
  const std::int32_t only_tag = t.only_tag;
  const auto& tag_of_pair = t.tag_of_pair;
  const auto tag_of = [&](std::size_t h) { return t.tag_of(h); };
  const auto size = [&](std::uint64_t v) {
    if (binary) out.put<std::uint64_t>(v, kNativeBig);
    else out << v;
  };
  const auto integer = [&](std::int32_t v) {
    if (binary) out.put<std::int32_t>(v, kNativeBig);
    else out << v;
  };
  const auto real = [&](double v) {
    if (binary) out.put<double>(v, kNativeBig);
    else out << v;
  };
  // Separators and line ends exist in the ASCII form only.
  const auto sp = [&] {
    if (!binary) out << ' ';
  };
  const auto nl = [&] {
    if (!binary) out << '\n';
  };
  // Bounding boxes of the volume entities.
  std::map<std::int32_t, BoundingBox> box;
  if (one_entity) {
    if (nh) box[only_tag] = bounding_box(mesh.points());
  } else {
    for (std::size_t h = 0; h < nh; ++h)
      for (auto v : mesh.cells()[h]) box[tag_of(h)].add(mesh.points()[v]);
  }
  std::map<std::int32_t, std::int32_t> phys_of_tag;
  for (const auto& [key, tag] : tag_of_pair) phys_of_tag[tag] = key.second;
  const std::int32_t node_entity = box.empty() ? 1 : box.begin()->first;
  out << "$Entities\n";
  size(np), sp(), size(0), sp(), size(sets.size()), sp(), size(box.size()), nl();
  // One point entity per node-set member (tags 1..np), at its node, the set's id as its
  // physical tag: a Gmsh point entity is one point.
  {
    std::int32_t tag = 0;
    for (const NodeSet* s : node_sets)
      for (const VertexId v : s->vertices) {
        integer(++tag);
        const Vec3& p = mesh.points()[v.idx()];
        for (double x : {p.x, p.y, p.z}) sp(), real(x);
        sp(), size(1), sp(), integer(s->id), nl();
      }
  }
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const BoundingBox& b = surface_box[i];
    integer(static_cast<std::int32_t>(i + 1));
    for (double x : {b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z}) sp(), real(sets[i].faces.empty() ? 0.0 : x);
    sp(), size(1), sp(), integer(sets[i].id), sp(), size(0), nl();
  }
  for (const auto& [tag, b] : box) {
    integer(tag);
    for (double x : {b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z}) sp(), real(x);
    const auto p = phys_of_tag[tag];
    sp(), size(p != 0 ? 1 : 0);
    if (p != 0) sp(), integer(p);
    sp(), size(0), nl();
  }
  if (binary) out << '\n';
  out << "$EndEntities\n";
  // All nodes in one block of the first volume (Gmsh accepts nodes of any entity there).
  out << "$Nodes\n";
  size(nv ? 1 : 0), sp(), size(nv), sp(), size(1), sp(), size(nv), nl();
  if (nv) {
    integer(3), sp(), integer(node_entity), sp(), integer(0), sp(), size(nv), nl();
    if (binary) {
      {
        BinaryOut<std::uint64_t> b(out, kNativeBig);
        for (std::size_t i = 0; i < nv; ++i) b(i + 1);
      }
      out.write(reinterpret_cast<const char*>(mesh.points().data()), 24 * nv);
    } else {
      for (std::size_t i = 0; i < nv; ++i) out << static_cast<std::uint64_t>(i + 1) << '\n';
      for (const Vec3& p : mesh.points()) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
    }
  }
  if (binary) out << '\n';
  out << "$EndNodes\n";
  // One block per run of consecutive hexes of the same entity keeps the hex order.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  if (one_entity) {
    if (nh) runs.push_back({0, nh});
  } else {
    for (std::size_t h = 0; h < nh; ++h) {
      if (runs.empty() || tag_of(runs.back().first) != tag_of(h)) runs.push_back({h, h});
      runs.back().second = h + 1;
    }
  }
  std::size_t quad_blocks = 0;
  for (const SideSet& set : sets) quad_blocks += set.faces.empty() ? 0 : 1;
  out << "$Elements\n";
  size(runs.size() + quad_blocks + np), sp(), size(nh + nq + np), sp(), size(1), sp(), size(nh + nq + np), nl();
  for (const auto& [b, e] : runs) {
    integer(3), sp(), integer(tag_of(b)), sp(), integer(5), sp(), size(e - b), nl();
    if (binary) {
      BinaryOut<std::uint64_t> o(out, kNativeBig);
      for (std::size_t h = b; h < e; ++h) {
        o(h + 1);
        for (auto v : mesh.cells()[h]) o(std::uint64_t{v} + 1);
      }
      continue;
    }
    for (std::size_t h = b; h < e; ++h) {
      out << static_cast<std::uint64_t>(h + 1);
      for (auto v : mesh.cells()[h]) out << ' ' << v + 1;
      out << '\n';
    }
  }
  // The side sets' quads, one block per set in its surface entity, numbered after the hexes.
  std::size_t q = 0;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    if (sets[i].faces.empty()) continue;
    integer(2), sp(), integer(static_cast<std::int32_t>(i + 1)), sp(), integer(3), sp(), size(sets[i].faces.size()), nl();
    for (std::size_t k = 0; k < sets[i].faces.size(); ++k, ++q) {
      size(nh + q + 1);
      for (auto v : quads[q].v) sp(), size(std::uint64_t{v} + 1);
      nl();
    }
  }
  // The node sets' points, one block per point entity, numbered after the quads.
  {
    std::int32_t entity = 0;
    std::uint64_t tag = nh + nq;
    for (const NodeSet* s : node_sets)
      for (const VertexId v : s->vertices) {
        integer(0), sp(), integer(++entity), sp(), integer(15), sp(), size(1), nl();
        size(++tag), sp(), size(std::uint64_t{v.value} + 1), nl();
      }
  }
  if (binary) out << '\n';
  out << "$EndElements\n";
}

}  // namespace

void write_gmsh(const HexMesh& mesh, Sink& out, bool v41, bool binary) {
  if (binary && !v41) throw Error("binary Gmsh is written as version 4.1 only (msh4), not 2.2");
  const GmshEntities entities = gmsh_entities(mesh);
  out << "$MeshFormat\n" << (v41 ? "4.1" : "2.2") << (binary ? " 1 8\n" : " 0 8\n");
  if (binary) {
    out.put<std::int32_t>(1, kNativeBig);
    out << '\n';
  }
  out << "$EndMeshFormat\n";
  // The side sets' and node sets' names, as the names of their surface and point
  // physical groups.
  const std::vector<const NodeSet*> node_sets = gmsh_node_sets(mesh);
  std::size_t named = 0;
  for (const SideSet& set : mesh.side_sets()) named += set.name.empty() ? 0 : 1;
  for (const NodeSet* set : node_sets) named += set->name.empty() ? 0 : 1;
  const auto name = [&](int dim, std::int32_t id, const std::string& text) {
    if (text.empty()) return;
    out << dim << ' ' << id << " \"";
    for (char c : text) out << (c == '"' || c == '\n' || c == '\r' ? '_' : c);
    out << "\"\n";
  };
  if (named) {
    out << "$PhysicalNames\n" << static_cast<std::uint64_t>(named) << '\n';
    for (const NodeSet* set : node_sets) name(0, set->id, set->name);
    for (const SideSet& set : mesh.side_sets()) name(2, set.id, set.name);
    out << "$EndPhysicalNames\n";
  }
  const std::vector<SideQuad> quads = side_quads(mesh);
  if (v41) write_gmsh41_body(mesh, out, binary, entities, quads, node_sets);
  else write_gmsh22_body(mesh, out, entities, quads, node_sets);
  write_data(out, mesh.vertex_attributes(), true, mesh.n_vertices(), binary);
  write_data(out, mesh.hex_attributes(), false, mesh.n_hexes(), binary, quads.size() + point_count(node_sets));
}
}  // namespace hexdual::io
