// Gmsh .msh reader (ASCII 2.2 and 4.1, version detected from $MeshFormat) and writer.
//
// 4.1 stores nodes and elements in entity blocks: "$Nodes" holds per block the node
// tags, then their coordinates; "$Elements" per block (dim, entity, type, count) the
// element rows; "$Entities" gives each volume's physical tags. Node and element tags may
// be sparse and unordered: they are remapped to 0-based ids in order of appearance.
// Element type 5 (8-node hexahedron) has VTK's node order. 0-2D elements (points, lines,
// triangles, quads, any order) are skipped; any other 3-D element is a ParseError. Each
// hex gets its physical tag ("gmsh_physical", 0 if none) and elementary entity tag
// ("gmsh_entity"). $NodeData / $ElementData (latest time step per name) become float64
// attributes, and other attributes are written that way (Gmsh data is real-valued, so
// int32 attributes come back as float64 with the same values).
#include <algorithm>
#include <limits>
#include <map>
#include <unordered_map>

#include "io_common.hpp"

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

class GmshReader {
 public:
  GmshReader(const std::string& path, std::string_view data) : r_(path, data) {}

  RawMesh read() {
    r_.expect("$MeshFormat");
    const auto ver = r_.expect_token("version");
    double v = 0;
    if (!parse_double(ver, v)) r_.fail("bad $MeshFormat version '" + std::string(ver.substr(0, 20)) + "'");
    if (v >= 2.0 && v < 3.0) v4_ = false;
    else if (v >= 4.1 && v < 5.0) v4_ = true;
    else r_.fail("unsupported Gmsh version " + std::string(ver) + " (2.2 and 4.1 are supported)");
    const auto ftype = r_.next_int("file type");
    if (ftype != 0) r_.fail("binary Gmsh files are not supported (file type " + std::to_string(ftype) + ")");
    (void)r_.next_int("data size");
    r_.expect("$EndMeshFormat");
    while (true) {
      const auto t = r_.next();
      if (t.empty()) break;
      if (t.empty() || t[0] != '$') r_.fail("expected a $Section, found '" + std::string(t.substr(0, 40)) + "'");
      const std::string sec(t.substr(1));
      if (sec == "Entities" && v4_) entities();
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
    raw_.cell_data.insert(raw_.cell_data.begin(), Attribute{"gmsh_entity", 1, std::move(entity_)});
    raw_.cell_data.insert(raw_.cell_data.begin(), Attribute{"gmsh_physical", 1, std::move(physical_)});
    for (auto& [name, a] : node_data_) raw_.point_data.push_back(std::move(a));
    for (auto& [name, a] : elem_data_) raw_.cell_data.push_back(std::move(a));
    return std::move(raw_);
  }

 private:
  void skip_section(const std::string& sec) {
    const std::string end = "$End" + sec;
    while (true) {
      const auto t = r_.next();
      if (t.empty()) r_.fail("unexpected end of file inside $" + sec + " (no " + end + ")");
      if (t == end) return;
    }
  }

  std::int32_t int32(std::int64_t v, const char* what) {
    if (v < std::numeric_limits<std::int32_t>::min() || v > std::numeric_limits<std::int32_t>::max())
      r_.fail(std::string(what) + " " + std::to_string(v) + " is out of the int32 range");
    return static_cast<std::int32_t>(v);
  }

  void entities() {
    std::uint64_t n[4];
    for (auto& k : n) k = r_.next_count("number of entities");
    for (int dim = 0; dim < 4; ++dim) {
      r_.check_fits(n[dim], 8, "entities");
      for (std::uint64_t i = 0; i < n[dim]; ++i) {
        const auto tag = r_.next_int("entity tag");
        for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) (void)r_.next_double("entity coordinate");
        const auto nphys = r_.next_count("number of physical tags");
        r_.check_fits(nphys, 2, "physical tags");
        std::int64_t first = 0;
        for (std::uint64_t p = 0; p < nphys; ++p) {
          const auto ph = r_.next_int("physical tag");
          if (p == 0) first = ph;
        }
        if (dim == 3) volume_physical_[tag] = int32(first, "physical tag");
        if (dim > 0) {
          const auto nb = r_.next_count("number of bounding entities");
          r_.check_fits(nb, 2, "bounding entities");
          for (std::uint64_t b = 0; b < nb; ++b) (void)r_.next_int("bounding entity tag");
        }
      }
    }
  }

  std::uint32_t add_node_tag(std::int64_t tag) {
    const auto id = static_cast<std::uint32_t>(node_of_tag_.size());
    if (!node_of_tag_.emplace(tag, id).second) r_.fail("node tag " + std::to_string(tag) + " appears twice");
    return id;
  }

  std::uint32_t node(std::int64_t tag) {
    const auto it = node_of_tag_.find(tag);
    if (it == node_of_tag_.end()) r_.fail("element refers to node " + std::to_string(tag) + ", which is not defined");
    return it->second;
  }

  void nodes2() {
    if (have_nodes_) r_.fail("second $Nodes section");
    const auto n = r_.next_count("number of nodes");
    r_.check_fits(n, 8, "nodes");
    if (n >= std::numeric_limits<std::uint32_t>::max()) r_.fail("too many nodes");
    raw_.points.resize(n);
    node_of_tag_.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      add_node_tag(r_.next_int("node tag"));
      raw_.points[i] = {r_.next_double("x"), r_.next_double("y"), r_.next_double("z")};
    }
    have_nodes_ = true;
  }

  void nodes4() {
    if (have_nodes_) r_.fail("second $Nodes section");
    const auto blocks = r_.next_count("number of node blocks");
    const auto n = r_.next_count("number of nodes");
    (void)r_.next_int("min node tag");
    (void)r_.next_int("max node tag");
    r_.check_fits(n, 8, "nodes");
    r_.check_fits(blocks, 8, "node blocks");
    if (n >= std::numeric_limits<std::uint32_t>::max()) r_.fail("too many nodes");
    raw_.points.reserve(n);
    node_of_tag_.reserve(n);
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const auto dim = r_.next_int("entity dimension");
      (void)r_.next_int("entity tag");
      const auto parametric = r_.next_int("parametric flag");
      const auto count = r_.next_count("number of nodes in block");
      if (dim < 0 || dim > 3) r_.fail("bad entity dimension " + std::to_string(dim));
      if (count > n - raw_.points.size()) r_.fail("node blocks hold more than the " + std::to_string(n) + " nodes announced");
      const std::size_t first = raw_.points.size();
      for (std::uint64_t i = 0; i < count; ++i) add_node_tag(r_.next_int("node tag"));
      raw_.points.resize(first + count);
      const int extra = parametric ? static_cast<int>(dim) : 0;
      for (std::uint64_t i = 0; i < count; ++i) {
        raw_.points[first + i] = {r_.next_double("x"), r_.next_double("y"), r_.next_double("z")};
        for (int k = 0; k < extra; ++k) (void)r_.next_double("parametric coordinate");
      }
    }
    if (raw_.points.size() != n)
      r_.fail("$Nodes announces " + std::to_string(n) + " nodes, the blocks hold " + std::to_string(raw_.points.size()));
    have_nodes_ = true;
  }

  void add_hex(std::int64_t elem_tag, const std::int64_t* tags, std::int32_t phys, std::int32_t ent) {
    HexCell c;
    for (int k = 0; k < 8; ++k) c[k] = node(tags[k]);
    if (!hex_of_tag_.emplace(elem_tag, static_cast<std::uint32_t>(raw_.cells.size())).second)
      r_.fail("element tag " + std::to_string(elem_tag) + " appears twice");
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
    for (std::uint64_t e = 0; e < n; ++e) {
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
      } else if (dim >= 0 && dim < 3) {
        for (int k = 0; k < gmsh_nodes(type); ++k) (void)r_.next_int("node tag");
      } else {
        refuse(type);
      }
    }
    have_elements_ = true;
  }

  void elements4() {
    if (!have_nodes_) r_.fail("$Elements before $Nodes");
    if (have_elements_) r_.fail("second $Elements section");
    const auto blocks = r_.next_count("number of element blocks");
    const auto n = r_.next_count("number of elements");
    (void)r_.next_int("min element tag");
    (void)r_.next_int("max element tag");
    r_.check_fits(n, 4, "elements");
    r_.check_fits(blocks, 8, "element blocks");
    std::uint64_t seen = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const auto dim = r_.next_int("entity dimension");
      const auto ent = r_.next_int("entity tag");
      const auto type = r_.next_int("element type");
      const auto count = r_.next_count("number of elements in block");
      if (count > n - seen) r_.fail("element blocks hold more than the " + std::to_string(n) + " elements announced");
      seen += count;
      if (dim < 0 || dim > 3) r_.fail("bad entity dimension " + std::to_string(dim));
      if (dim < 3) {
        // Lower-dimensional blocks are skipped whatever their type: one element per row.
        const int per = gmsh_nodes(type);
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
      if (type != 5) refuse(type);
      const auto it = volume_physical_.find(ent);
      const std::int32_t phys = it == volume_physical_.end() ? 0 : it->second;
      const std::int32_t ent32 = int32(ent, "entity tag");
      for (std::uint64_t e = 0; e < count; ++e) {
        const auto tag = r_.next_int("element tag");
        std::int64_t nodes[8];
        for (auto& x : nodes) x = r_.next_int("node tag");
        add_hex(tag, nodes, phys, ent32);
      }
    }
    if (seen != n) r_.fail("$Elements announces " + std::to_string(n) + " elements, the blocks hold " + std::to_string(seen));
    have_elements_ = true;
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
    r_.check_fits(static_cast<std::uint64_t>(count), 4, "data rows");
    const std::size_t n = nodal ? raw_.points.size() : raw_.cells.size();
    Attribute a;
    a.name = name;
    a.components = static_cast<int>(comps);
    std::vector<double> vals(n * static_cast<std::size_t>(comps), 0.0);
    for (std::int64_t row = 0; row < count; ++row) {
      const auto tag = r_.next_int("entity tag");
      std::size_t idx = kInvalidIndex;
      if (nodal) {
        const auto f = node_of_tag_.find(tag);
        if (f == node_of_tag_.end()) r_.fail("$NodeData refers to node " + std::to_string(tag) + ", which is not defined");
        idx = f->second;
      } else {
        // Data on skipped (non-hex) elements is dropped.
        const auto f = hex_of_tag_.find(tag);
        if (f != hex_of_tag_.end()) idx = f->second;
      }
      for (std::int64_t k = 0; k < comps; ++k) {
        const double x = r_.next_double("data value");
        if (idx != kInvalidIndex) vals[idx * static_cast<std::size_t>(comps) + static_cast<std::size_t>(k)] = x;
      }
    }
    r_.expect(end);
    a.values = std::move(vals);
    (nodal ? node_data_ : elem_data_)[name] = std::move(a);
  }

  Reader r_;
  RawMesh raw_;
  bool v4_ = false, have_nodes_ = false, have_elements_ = false;
  std::unordered_map<std::int64_t, std::uint32_t> node_of_tag_, hex_of_tag_;
  std::unordered_map<std::int64_t, std::int32_t> volume_physical_;
  std::vector<std::int32_t> physical_, entity_;
  std::map<std::string, Attribute> node_data_, elem_data_;
};

const std::vector<std::int32_t>* int_attr(const AttributeSet& set, const char* name) {
  const Attribute* a = set.find(name);
  if (!a || !a->is_int() || a->components != 1) return nullptr;
  return &std::get<std::vector<std::int32_t>>(a->values);
}

void write_data(Sink& out, const AttributeSet& set, bool nodal, std::size_t n) {
  for (const Attribute& a : set.all()) {
    if (a.name == "gmsh_physical" || a.name == "gmsh_entity") continue;
    // Gmsh views hold scalars, vectors or tensors only.
    if (a.components != 1 && a.components != 3 && a.components != 9) continue;
    out << (nodal ? "$NodeData\n" : "$ElementData\n") << "1\n\"";
    for (char c : a.name) out << (c == '"' || c == '\n' ? '_' : c);
    out << "\"\n1\n0\n3\n0\n" << static_cast<std::int64_t>(a.components) << '\n' << static_cast<std::uint64_t>(n) << '\n';
    const auto k = static_cast<std::size_t>(a.components);
    std::visit(
        [&](const auto& v) {
          for (std::size_t i = 0; i < n; ++i) {
            out << static_cast<std::uint64_t>(i + 1);
            for (std::size_t j = 0; j < k; ++j) out << ' ' << static_cast<double>(v[i * k + j]);
            out << '\n';
          }
        },
        a.values);
    out << (nodal ? "$EndNodeData\n" : "$EndElementData\n");
  }
}

}  // namespace

RawMesh read_gmsh(const std::string& path, std::string_view data) { return GmshReader(path, data).read(); }

void write_gmsh(const HexMesh& mesh, Sink& out, bool v41) {
  const std::size_t nh = mesh.n_hexes(), nv = mesh.n_vertices();
  const auto* phys_attr = int_attr(mesh.hex_attributes(), "gmsh_physical");
  const auto* ent_attr = int_attr(mesh.hex_attributes(), "gmsh_entity");
  const auto phys = [&](std::size_t h) { return phys_attr ? (*phys_attr)[h] : 0; };
  const auto ent = [&](std::size_t h) { return ent_attr ? (*ent_attr)[h] : 1; };

  // Volume entities: one per (entity, physical) pair. The entity tags are kept if each
  // is positive and carries one physical tag; otherwise the pairs are numbered 1..k.
  std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> tag_of_pair;
  std::map<std::int32_t, std::int32_t> phys_of_entity;
  bool keep = true;
  for (std::size_t h = 0; h < nh; ++h) {
    const auto key = std::make_pair(ent(h), phys(h));
    if (tag_of_pair.emplace(key, 0).second) {
      if (key.first <= 0 || !phys_of_entity.emplace(key.first, key.second).second) keep = false;
    }
  }
  std::int32_t next = 1;
  for (auto& [key, tag] : tag_of_pair) tag = keep ? key.first : next++;
  std::vector<std::int32_t> hex_tag(nh);
  for (std::size_t h = 0; h < nh; ++h) hex_tag[h] = tag_of_pair[{ent(h), phys(h)}];

  out << "$MeshFormat\n" << (v41 ? "4.1" : "2.2") << " 0 8\n$EndMeshFormat\n";
  if (!v41) {
    out << "$Nodes\n" << static_cast<std::uint64_t>(nv) << '\n';
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec3& p = mesh.points()[i];
      out << static_cast<std::uint64_t>(i + 1) << ' ' << p.x << ' ' << p.y << ' ' << p.z << '\n';
    }
    out << "$EndNodes\n$Elements\n" << static_cast<std::uint64_t>(nh) << '\n';
    for (std::size_t h = 0; h < nh; ++h) {
      out << static_cast<std::uint64_t>(h + 1) << " 5 2 " << phys(h) << ' ' << hex_tag[h];
      for (auto v : mesh.cells()[h]) out << ' ' << v + 1;
      out << '\n';
    }
    out << "$EndElements\n";
  } else {
    // Bounding boxes of the volume entities.
    std::map<std::int32_t, BoundingBox> box;
    for (std::size_t h = 0; h < nh; ++h)
      for (auto v : mesh.cells()[h]) box[hex_tag[h]].add(mesh.points()[v]);
    std::map<std::int32_t, std::int32_t> phys_of_tag;
    for (const auto& [key, tag] : tag_of_pair) phys_of_tag[tag] = key.second;
    const std::int32_t node_entity = box.empty() ? 1 : box.begin()->first;
    out << "$Entities\n0 0 0 " << static_cast<std::uint64_t>(box.size()) << '\n';
    for (const auto& [tag, b] : box) {
      out << tag << ' ' << b.min.x << ' ' << b.min.y << ' ' << b.min.z << ' ' << b.max.x << ' ' << b.max.y << ' ' << b.max.z;
      const auto p = phys_of_tag[tag];
      if (p != 0) out << " 1 " << p;
      else out << " 0";
      out << " 0\n";
    }
    out << "$EndEntities\n";
    // All nodes in one block of the first volume (Gmsh accepts nodes of any entity there).
    out << "$Nodes\n" << static_cast<std::uint64_t>(nv ? 1 : 0) << ' ' << static_cast<std::uint64_t>(nv) << " 1 "
        << static_cast<std::uint64_t>(nv) << '\n';
    if (nv) {
      out << "3 " << node_entity << " 0 " << static_cast<std::uint64_t>(nv) << '\n';
      for (std::size_t i = 0; i < nv; ++i) out << static_cast<std::uint64_t>(i + 1) << '\n';
      for (const Vec3& p : mesh.points()) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
    }
    out << "$EndNodes\n";
    // One block per run of consecutive hexes of the same entity keeps the hex order.
    std::vector<std::pair<std::size_t, std::size_t>> runs;
    for (std::size_t h = 0; h < nh; ++h) {
      if (runs.empty() || hex_tag[runs.back().first] != hex_tag[h]) runs.push_back({h, h});
      runs.back().second = h + 1;
    }
    out << "$Elements\n" << static_cast<std::uint64_t>(runs.size()) << ' ' << static_cast<std::uint64_t>(nh) << " 1 "
        << static_cast<std::uint64_t>(nh) << '\n';
    for (const auto& [b, e] : runs) {
      out << "3 " << hex_tag[b] << " 5 " << static_cast<std::uint64_t>(e - b) << '\n';
      for (std::size_t h = b; h < e; ++h) {
        out << static_cast<std::uint64_t>(h + 1);
        for (auto v : mesh.cells()[h]) out << ' ' << v + 1;
        out << '\n';
      }
    }
    out << "$EndElements\n";
  }
  write_data(out, mesh.vertex_attributes(), true, nv);
  write_data(out, mesh.hex_attributes(), false, nh);
}

}  // namespace hexdual::io
