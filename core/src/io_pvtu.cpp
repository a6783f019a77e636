// Parallel VTU (io.hpp): the index written, and read with its pieces glued by the exact
// global node id each piece carries (never by coordinates).
#include <filesystem>
#include <unordered_map>

#include "io_common.hpp"

namespace hexdual {

namespace {

std::string vtk_type(const PvtuArray& a) { return a.is_int ? "Int32" : "Float64"; }

bool same_schema(const Attribute& a, const Attribute& b) {
  return a.name == b.name && a.components == b.components && a.is_int() == b.is_int();
}

std::string schema_text(const Attribute& a) {
  return quote(a.name) + " (" + (a.is_int() ? "Int32" : "Float64") + ", " + std::to_string(a.components) + " components)";
}

/// Every piece's arrays as the first piece's: same names in the same order, same types.
void check_arrays(const std::vector<Attribute>& first, const std::vector<Attribute>& now, const std::string& pvtu,
                  std::size_t line, const std::string& piece, const char* kind) {
  for (std::size_t i = 0; i < std::max(first.size(), now.size()); ++i) {
    if (i < first.size() && i < now.size() && same_schema(first[i], now[i])) continue;
    const std::string a = i < first.size() ? schema_text(first[i]) : std::string("none");
    const std::string b = i < now.size() ? schema_text(now[i]) : std::string("none");
    throw ParseError(pvtu, line, "piece " + quote(piece) + ": its " + kind + " array " + std::to_string(i) + " is " + b +
                                     ", the first piece's " + a + " (every piece must carry the same arrays)");
  }
}

template <class T>
void append_values(Attribute& to, const Attribute& from) {
  auto& dst = std::get<AttributeValues<T>>(to.values);
  const auto& src = std::get<AttributeValues<T>>(from.values);
  dst.insert(dst.end(), src.begin(), src.end());
}

}  // namespace

PvtuPiecePath pvtu_piece_path(const std::string& pvtu, int index) {
  const std::filesystem::path p(pvtu);
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".pvtu") throw Error(escape_text(pvtu, 200) + ": a parallel VTU index must end in .pvtu");
  const std::string source = p.stem().string() + "_" + std::to_string(index) + ".vtu";
  return {(p.parent_path() / source).string(), source};
}

void write_pvtu(const std::string& path, std::span<const std::string> pieces, std::span<const PvtuArray> point_data,
                std::span<const PvtuArray> cell_data) {
  if (pieces.empty()) throw Error(escape_text(path, 200) + ": a parallel VTU needs at least one piece");
  io::write_atomically(path, [&](io::Sink& out) {
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
           "  <PUnstructuredGrid GhostLevel=\"0\">\n";
    auto arrays = [&](const char* tag, std::span<const PvtuArray> list) {
      out << "    <" << tag << ">\n";
      for (const PvtuArray& a : list)
        out << "      <PDataArray type=\"" << vtk_type(a) << "\" Name=\"" << io::pvtu_xml_escape(a.name)
            << "\" NumberOfComponents=\"" << std::to_string(a.components) << "\"/>\n";
      out << "    </" << tag << ">\n";
    };
    arrays("PPointData", point_data);
    arrays("PCellData", cell_data);
    out << "    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n    </PPoints>\n";
    for (const std::string& s : pieces) out << "    <Piece Source=\"" << io::pvtu_xml_escape(s) << "\"/>\n";
    out << "  </PUnstructuredGrid>\n</VTKFile>\n";
  });
}

namespace io {

RawMesh read_pvtu(const std::string& path, const ReadOptions& options) {
  std::vector<PvtuSource> sources;
  {
    const Input in = Input::open(path);
    sources = read_pvtu_sources(path, in);
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  ReadOptions piece_options = options;
  piece_options.format = MeshFormat::Vtu;  // a piece is a VTU (never another index)
  piece_options.on_note = nullptr;
  RawMesh out;
  std::unordered_map<std::uint64_t, std::uint32_t> point_of_id;
  std::vector<std::string> piece_of_point;  // per glued point: the piece that gave it (for errors)
  std::size_t id_array = 0;
  for (std::size_t p = 0; p < sources.size(); ++p) {
    const PvtuSource& src = sources[p];
    const std::string file = (dir / src.file).string();
    RawMesh piece = read_raw_mesh(file, piece_options);
    if (!piece.side_sets.empty() || !piece.node_sets.empty())
      throw ParseError(path, src.line, "piece " + quote(src.file) + " has side sets or node sets, which are not glued across pieces");
    std::size_t at = piece.point_data.size();
    for (std::size_t i = 0; i < piece.point_data.size(); ++i)
      if (piece.point_data[i].name == keys::global_node_id.name) at = i;
    if (at == piece.point_data.size() || piece.point_data[at].components != 1)
      throw ParseError(path, src.line, "piece " + quote(src.file) + " has no point data 'global_node_id' (one integer per point): "
                                       "the pieces of a parallel VTU are glued by it, never by coordinates");
    if (p == 0) {
      id_array = at;
      out.point_data = piece.point_data;
      for (Attribute& a : out.point_data) std::visit([](auto& v) { v.clear(); }, a.values);
      out.cell_data = piece.cell_data;
      for (Attribute& a : out.cell_data) std::visit([](auto& v) { v.clear(); }, a.values);
    }
    check_arrays(out.point_data, piece.point_data, path, src.line, src.file, "point");
    check_arrays(out.cell_data, piece.cell_data, path, src.line, src.file, "cell");
    // The piece's points by id: a known id is that point (its coordinates must agree).
    const Attribute& ids = piece.point_data[at];
    std::vector<std::uint32_t> glued(piece.points.size());
    std::vector<std::uint32_t> new_points;  // the piece's points that are new, in order
    for (std::size_t i = 0; i < piece.points.size(); ++i) {
      std::uint64_t id = 0;
      if (ids.is_int()) {
        const std::int32_t v = std::get<0>(ids.values)[i];
        if (v < 0) throw ParseError(path, src.line, "piece " + quote(src.file) + ": point " + std::to_string(i) +
                                                        " has global_node_id " + std::to_string(v) + " (negative)");
        id = static_cast<std::uint64_t>(v);
      } else {
        const double v = std::get<1>(ids.values)[i];
        if (!(v >= 0 && v < 9007199254740992.0) || v != static_cast<double>(static_cast<std::uint64_t>(v)))
          throw ParseError(path, src.line, "piece " + quote(src.file) + ": point " + std::to_string(i) + " has global_node_id " +
                                               short_number(v) + " (not an integer in 0 .. 2^53)");
        id = static_cast<std::uint64_t>(v);
      }
      const auto [it, fresh] = point_of_id.try_emplace(id, static_cast<std::uint32_t>(out.points.size() + new_points.size()));
      if (fresh) {
        new_points.push_back(static_cast<std::uint32_t>(i));
      } else if (it->second < out.points.size()) {
        const Vec3& a = out.points[it->second];
        const Vec3& b = piece.points[i];
        if (a.x != b.x || a.y != b.y || a.z != b.z)
          throw ParseError(path, src.line, "piece " + quote(src.file) + ": point " + std::to_string(i) + " (global_node_id " +
                                               std::to_string(id) + ") is at (" + short_number(b.x) + ", " + short_number(b.y) +
                                               ", " + short_number(b.z) + "), piece " + quote(piece_of_point[it->second]) +
                                               " has it at (" + short_number(a.x) + ", " + short_number(a.y) + ", " +
                                               short_number(a.z) + ")");
      } else {
        throw ParseError(path, src.line, "piece " + quote(src.file) + ": global_node_id " + std::to_string(id) +
                                             " is on two of its points");
      }
      glued[i] = it->second;
    }
    for (std::uint32_t i : new_points) {
      out.points.push_back(piece.points[i]);
      piece_of_point.push_back(src.file);
    }
    for (std::size_t a = 0; a < out.point_data.size(); ++a) {
      Attribute& to = out.point_data[a];
      const Attribute& from = piece.point_data[a];
      const auto w = static_cast<std::size_t>(from.components);
      std::visit(
          [&](auto& dst) {
            const auto& s = std::get<std::decay_t<decltype(dst)>>(from.values);
            for (std::uint32_t i : new_points) dst.insert(dst.end(), s.begin() + static_cast<std::ptrdiff_t>(i * w),
                                                          s.begin() + static_cast<std::ptrdiff_t>((i + 1) * w));
          },
          to.values);
    }
    for (HexCell c : piece.cells) {
      for (std::uint32_t& v : c) v = glued[v];
      out.cells.push_back(c);
    }
    for (std::size_t a = 0; a < out.cell_data.size(); ++a) {
      if (out.cell_data[a].is_int()) append_values<std::int32_t>(out.cell_data[a], piece.cell_data[a]);
      else append_values<double>(out.cell_data[a], piece.cell_data[a]);
    }
    for (const std::string& n : piece.notes) out.notes.push_back("piece " + src.file + ": " + n);
  }
  (void)id_array;
  return out;
}

}  // namespace io

}  // namespace hexdual
