// VTU (VTK XML UnstructuredGrid) reader and writer.
//
// Reads DataArrays in format="ascii", format="binary" (inline base64) and
// format="appended" (<AppendedData encoding="raw"|"base64">), with UInt32 or UInt64
// block headers, little or big endian, uncompressed or vtkZLibDataCompressor
// (header: nblocks, uncompressed block size, uncompressed size of the last block, then
// the compressed size of each block). A small XML tokenizer is enough for this subset;
// the appended section holds raw bytes, so tokenizing stops at its '_' marker.
// Writes ASCII by default, or binary as appended raw (ParaView's default), appended
// base64 or inline base64, optionally zlib-compressed, with UInt64 headers.
#include <zlib.h>

#include <algorithm>
#include <limits>

#include "io_common.hpp"

namespace hexdual::io {
namespace {

struct XmlNode {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attrs;
  std::vector<std::size_t> children;
  std::size_t content_begin = 0, content_end = 0;  // text between the tags
  std::size_t line = 1;
  [[nodiscard]] const std::string* attr(std::string_view key) const {
    for (const auto& [k, v] : attrs)
      if (k == key) return &v;
    return nullptr;
  }
};

/// Parses the XML elements of a VTU file into a flat node list (node 0 is the root).
/// Stops at <AppendedData>, whose payload offset is recorded.
class XmlParser {
 public:
  XmlParser(const std::string& file, std::string_view data) : file_(file), d_(data) {}

  std::vector<XmlNode> nodes;
  std::size_t appended_begin = std::string::npos;  // first byte after '_'
  std::size_t appended_line = 0;
  std::string appended_encoding;

  void parse() {
    std::vector<std::size_t> stack;
    while (true) {
      const auto lt = find('<');
      if (lt == std::string::npos) break;
      // Text before a tag is content of the open element (recorded by its start).
      pos_ = lt;
      if (starts("<?")) {
        skip_past("?>");
        continue;
      }
      if (starts("<!--")) {
        skip_past("-->");
        continue;
      }
      if (starts("<!")) {
        skip_past(">");
        continue;
      }
      if (starts("</")) {
        advance(2);
        const std::string name = read_name();
        skip_ws();
        if (!starts(">")) fail("malformed closing tag </" + name);
        if (stack.empty() || nodes[stack.back()].name != name)
          fail("closing tag </" + name + "> does not match " +
               (stack.empty() ? std::string("any open element") : "<" + nodes[stack.back()].name + ">"));
        nodes[stack.back()].content_end = lt;
        stack.pop_back();
        advance(1);
        continue;
      }
      advance(1);
      XmlNode n;
      n.line = line_;
      n.name = read_name();
      if (n.name.empty()) fail("malformed tag");
      bool self_closing = false;
      while (true) {
        skip_ws();
        if (pos_ >= d_.size()) fail("unexpected end of file inside <" + n.name + ">");
        if (starts("/>")) {
          self_closing = true;
          advance(2);
          break;
        }
        if (starts(">")) {
          advance(1);
          break;
        }
        std::string key = read_name();
        if (key.empty()) fail("malformed attribute in <" + n.name + ">");
        skip_ws();
        if (!starts("=")) fail("attribute " + key + " in <" + n.name + "> has no value");
        advance(1);
        skip_ws();
        if (pos_ >= d_.size() || (d_[pos_] != '"' && d_[pos_] != '\'')) fail("attribute " + key + " value is not quoted");
        const char q = d_[pos_];
        advance(1);
        const auto end = d_.find(q, pos_);
        if (end == std::string::npos) fail("unterminated attribute value");
        std::string value = unescape(d_.substr(pos_, end - pos_));
        while (pos_ < end) advance(1);
        advance(1);
        n.attrs.emplace_back(std::move(key), std::move(value));
      }
      n.content_begin = n.content_end = pos_;
      const std::size_t id = nodes.size();
      if (!stack.empty()) nodes[stack.back()].children.push_back(id);
      else if (!nodes.empty()) fail("more than one root element");
      const bool appended = n.name == "AppendedData";
      nodes.push_back(std::move(n));
      if (appended) {
        if (const auto* e = nodes.back().attr("encoding")) appended_encoding = *e;
        const auto us = d_.find('_', pos_);
        if (self_closing || us == std::string::npos) fail("AppendedData has no '_' marker");
        for (std::size_t p = pos_; p < us; ++p)
          if (d_[p] != ' ' && d_[p] != '\n' && d_[p] != '\r' && d_[p] != '\t') fail("unexpected text before '_' in AppendedData");
        appended_line = nodes.back().line;
        appended_begin = us + 1;
        return;  // raw bytes follow; nothing after them is needed
      }
      if (!self_closing) stack.push_back(id);
    }
    if (!stack.empty()) fail("unexpected end of file: <" + nodes[stack.back()].name + "> is not closed");
    if (nodes.empty()) fail("no XML elements");
  }

 private:
  [[noreturn]] void fail(const std::string& m) const { throw ParseError(file_, line_, m); }
  std::size_t find(char c) const { return d_.find(c, pos_); }
  bool starts(std::string_view s) const { return d_.substr(pos_, s.size()) == s; }
  void advance(std::size_t n) {
    for (std::size_t i = 0; i < n && pos_ < d_.size(); ++i)
      if (d_[pos_++] == '\n') ++line_;
  }
  void skip_ws() {
    while (pos_ < d_.size() && (d_[pos_] == ' ' || d_[pos_] == '\n' || d_[pos_] == '\r' || d_[pos_] == '\t')) advance(1);
  }
  void skip_past(std::string_view s) {
    const auto e = d_.find(s, pos_);
    if (e == std::string::npos) fail("unterminated markup");
    while (pos_ < e + s.size()) advance(1);
  }
  std::string read_name() {
    const auto b = pos_;
    while (pos_ < d_.size()) {
      const char c = d_[pos_];
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.')) break;
      ++pos_;
    }
    return std::string(d_.substr(b, pos_ - b));
  }
  static std::string unescape(std::string_view s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '&') {
        const auto semi = s.find(';', i);
        if (semi != std::string::npos) {
          const auto ent = s.substr(i + 1, semi - i - 1);
          char c = 0;
          if (ent == "lt") c = '<';
          else if (ent == "gt") c = '>';
          else if (ent == "amp") c = '&';
          else if (ent == "quot") c = '"';
          else if (ent == "apos") c = '\'';
          if (c) {
            out += c;
            i = semi;
            continue;
          }
        }
      }
      out += s[i];
    }
    return out;
  }

  const std::string& file_;
  std::string_view d_;
  std::size_t pos_ = 0, line_ = 1;
};

bool scalar_from_vtu(std::string_view t, Scalar& s) {
  if (t == "Int8") s = Scalar::Int8;
  else if (t == "UInt8") s = Scalar::UInt8;
  else if (t == "Int16") s = Scalar::Int16;
  else if (t == "UInt16") s = Scalar::UInt16;
  else if (t == "Int32") s = Scalar::Int32;
  else if (t == "UInt32") s = Scalar::UInt32;
  else if (t == "Int64") s = Scalar::Int64;
  else if (t == "UInt64") s = Scalar::UInt64;
  else if (t == "Float32") s = Scalar::Float32;
  else if (t == "Float64") s = Scalar::Float64;
  else return false;
  return true;
}

/// One DataArray's values, decoded as doubles and (for index arrays) int64.
struct ArrayData {
  Scalar type = Scalar::Float64;
  int components = 1;
  std::string name;
  std::vector<double> d;
  std::vector<std::int64_t> i;
  [[nodiscard]] std::size_t size() const { return scalar_is_float(type) ? d.size() : i.size(); }
};

class VtuReader {
 public:
  VtuReader(const std::string& path, std::string_view data) : file_(path), d_(data), xml_(file_, data) {}

  RawMesh read() {
    xml_.parse();
    const XmlNode& root = xml_.nodes[0];
    if (root.name != "VTKFile") fail(root, "root element is <" + root.name + ">, expected <VTKFile>");
    const auto* type = root.attr("type");
    if (!type || *type != "UnstructuredGrid")
      fail(root, "VTKFile type '" + (type ? *type : std::string()) + "' is not supported (only UnstructuredGrid)");
    if (const auto* bo = root.attr("byte_order")) {
      if (*bo == "BigEndian") big_ = true;
      else if (*bo != "LittleEndian") fail(root, "unknown byte_order '" + *bo + "'");
    }
    if (const auto* ht = root.attr("header_type")) {
      if (*ht == "UInt64") header64_ = true;
      else if (*ht != "UInt32") fail(root, "unsupported header_type '" + *ht + "'");
    }
    if (const auto* c = root.attr("compressor")) {
      if (*c == "vtkZLibDataCompressor") zlib_ = true;
      else if (!c->empty()) fail(root, "unsupported compressor '" + *c + "' (only vtkZLibDataCompressor)");
    }
    const XmlNode* grid = child(root, "UnstructuredGrid");
    if (!grid) fail(root, "no <UnstructuredGrid>");
    std::vector<const XmlNode*> pieces;
    for (auto c : grid->children)
      if (xml_.nodes[c].name == "Piece") pieces.push_back(&xml_.nodes[c]);
    if (pieces.size() != 1) fail(*grid, "expected exactly one <Piece>, found " + std::to_string(pieces.size()));
    return read_piece(*pieces[0]);
  }

 private:
  [[noreturn]] void fail(const XmlNode& n, const std::string& m) const { throw ParseError(file_, n.line, m); }

  const XmlNode* child(const XmlNode& n, std::string_view name) const {
    for (auto c : n.children)
      if (xml_.nodes[c].name == name) return &xml_.nodes[c];
    return nullptr;
  }

  std::uint64_t count_attr(const XmlNode& n, const char* key) const {
    const auto* v = n.attr(key);
    std::int64_t k = 0;
    if (!v || !parse_int(*v, k) || k < 0) fail(n, std::string("missing or bad ") + key);
    return static_cast<std::uint64_t>(k);
  }

  RawMesh read_piece(const XmlNode& piece) {
    const auto np = count_attr(piece, "NumberOfPoints");
    const auto nc = count_attr(piece, "NumberOfCells");
    // Every point and cell needs at least a byte of data somewhere (even compressed).
    if (np > d_.size() * 1100 || nc > d_.size() * 1100) fail(piece, "NumberOfPoints/NumberOfCells cannot fit in this file");
    if (np >= std::numeric_limits<std::uint32_t>::max()) fail(piece, "too many points");
    RawMesh raw;
    const XmlNode* pts = child(piece, "Points");
    if (!pts || pts->children.empty()) fail(piece, "no <Points> DataArray");
    {
      const XmlNode& a = xml_.nodes[pts->children[0]];
      ArrayData v = array(a);
      if (v.components != 3) fail(a, "Points must have 3 components");
      if (v.size() != 3 * np) fail(a, "Points has " + std::to_string(v.size()) + " values for " + std::to_string(np) + " points");
      if (!scalar_is_float(v.type)) {
        v.d.assign(v.i.begin(), v.i.end());
      }
      raw.points.resize(np);
      for (std::size_t k = 0; k < np; ++k) raw.points[k] = {v.d[3 * k], v.d[3 * k + 1], v.d[3 * k + 2]};
    }
    const XmlNode* cells = child(piece, "Cells");
    if (!cells) fail(piece, "no <Cells>");
    const XmlNode *conn_n = nullptr, *off_n = nullptr, *types_n = nullptr;
    for (auto c : cells->children) {
      const XmlNode& a = xml_.nodes[c];
      const auto* name = a.attr("Name");
      if (!name) continue;
      if (*name == "connectivity") conn_n = &a;
      else if (*name == "offsets") off_n = &a;
      else if (*name == "types") types_n = &a;
      else if (*name == "faces" || *name == "faceoffsets") fail(a, "polyhedral cells are not supported");
    }
    if (!conn_n || !off_n || !types_n) fail(*cells, "<Cells> needs connectivity, offsets and types arrays");
    const ArrayData off = index_array(*off_n);
    const ArrayData types = index_array(*types_n);
    const ArrayData conn = index_array(*conn_n);
    if (off.i.size() != nc) fail(*off_n, "offsets has " + std::to_string(off.i.size()) + " entries for " + std::to_string(nc) + " cells");
    if (types.i.size() != nc) fail(*types_n, "types has " + std::to_string(types.i.size()) + " entries for " + std::to_string(nc) + " cells");
    for (std::size_t c = 0; c < nc; ++c) {
      if (types.i[c] != 12)
        fail(*types_n, "cell " + std::to_string(c) + " has VTK cell type " + std::to_string(types.i[c]) +
                           "; only hexahedra (12) are supported");
      if (off.i[c] != static_cast<std::int64_t>(8 * (c + 1)))
        fail(*off_n, "cell " + std::to_string(c) + " does not have 8 nodes (offset " + std::to_string(off.i[c]) + ")");
    }
    if (conn.i.size() != 8 * nc) fail(*conn_n, "connectivity has " + std::to_string(conn.i.size()) + " entries for " + std::to_string(nc) + " hexes");
    raw.cells.resize(nc);
    for (std::size_t k = 0; k < conn.i.size(); ++k) {
      const auto v = conn.i[k];
      if (v < 0 || v >= static_cast<std::int64_t>(np))
        fail(*conn_n, "cell " + std::to_string(k / 8) + " refers to point " + std::to_string(v) + ", out of range [0, " +
                          std::to_string(np) + ")");
      raw.cells[k / 8][k % 8] = static_cast<std::uint32_t>(v);
    }
    data_arrays(child(piece, "PointData"), np, raw.point_data);
    data_arrays(child(piece, "CellData"), nc, raw.cell_data);
    return raw;
  }

  void data_arrays(const XmlNode* section, std::uint64_t n, std::vector<Attribute>& out) {
    if (!section) return;
    for (auto c : section->children) {
      const XmlNode& a = xml_.nodes[c];
      if (a.name != "DataArray") continue;
      ArrayData v = array(a);
      if (v.size() != n * static_cast<std::uint64_t>(v.components))
        fail(a, "DataArray '" + v.name + "' has " + std::to_string(v.size()) + " values, expected " +
                    std::to_string(n) + " x " + std::to_string(v.components));
      Attribute at;
      at.name = v.name.empty() ? std::string("array") + std::to_string(out.size()) : v.name;
      at.components = v.components;
      std::vector<std::int32_t> iv;
      bool is_int = !scalar_is_float(v.type);
      if (is_int) {
        iv.reserve(v.i.size());
        for (auto x : v.i) {
          if (x < std::numeric_limits<std::int32_t>::min() || x > std::numeric_limits<std::int32_t>::max()) {
            is_int = false;
            break;
          }
          iv.push_back(static_cast<std::int32_t>(x));
        }
      }
      if (is_int) at.values = std::move(iv);
      else if (scalar_is_float(v.type)) at.values = std::move(v.d);
      else at.values = std::vector<double>(v.i.begin(), v.i.end());
      std::erase_if(out, [&](const Attribute& x) { return x.name == at.name; });
      out.push_back(std::move(at));
    }
  }

  ArrayData index_array(const XmlNode& a) {
    ArrayData v = array(a);
    if (scalar_is_float(v.type)) fail(a, "DataArray '" + v.name + "' must have an integer type");
    return v;
  }

  /// Decodes one DataArray in any of the supported encodings.
  ArrayData array(const XmlNode& a) {
    if (a.name != "DataArray") fail(a, "expected <DataArray>, found <" + a.name + ">");
    ArrayData v;
    const auto* type = a.attr("type");
    if (!type || !scalar_from_vtu(*type, v.type)) fail(a, "DataArray has missing or unsupported type '" + (type ? *type : std::string()) + "'");
    if (const auto* nm = a.attr("Name")) v.name = *nm;
    if (a.attr("NumberOfComponents")) {
      const auto k = count_attr(a, "NumberOfComponents");
      if (k < 1 || k > 1024) fail(a, "bad NumberOfComponents");
      v.components = static_cast<int>(k);
    }
    const std::string format = a.attr("format") ? *a.attr("format") : std::string("ascii");
    if (format == "ascii") {
      // Line numbers continue from the element's line. The values end at the first child
      // element: VTK's writer puts <InformationKey> elements (value ranges) after them.
      std::string_view text = d_.substr(a.content_begin, a.content_end - a.content_begin);
      text = text.substr(0, std::min(text.size(), text.find('<')));
      Reader counted(file_, text);
      const bool fl = scalar_is_float(v.type);
      while (true) {
        const auto t = counted.next();
        if (t.empty()) break;
        const std::size_t line = a.line + counted.token_line() - 1;
        if (fl) {
          double x;
          if (!parse_double(t, x)) throw ParseError(file_, line, "bad number '" + std::string(t.substr(0, 40)) + "' in DataArray '" + v.name + "'");
          v.d.push_back(x);
        } else {
          std::int64_t x;
          if (!parse_int(t, x)) throw ParseError(file_, line, "bad integer '" + std::string(t.substr(0, 40)) + "' in DataArray '" + v.name + "'");
          v.i.push_back(x);
        }
      }
      return v;
    }
    std::string bytes;
    std::size_t where = 0;
    try {
      if (format == "binary") {
        where = a.content_begin;
        bytes = block_from_base64(d_.substr(0, a.content_end), a.content_begin);
      } else if (format == "appended") {
        if (xml_.appended_begin == std::string::npos) fail(a, "format=\"appended\" but the file has no <AppendedData>");
        const auto off = count_attr(a, "offset");
        if (off > d_.size() - xml_.appended_begin) fail(a, "appended offset " + std::to_string(off) + " is past the end of the file");
        where = xml_.appended_begin + off;
        if (xml_.appended_encoding == "base64") bytes = block_from_base64(d_, where);
        else if (xml_.appended_encoding == "raw") bytes = block_from_raw(where);
        else fail(a, "unsupported AppendedData encoding '" + xml_.appended_encoding + "'");
      } else {
        fail(a, "unsupported DataArray format '" + format + "'");
      }
    } catch (const ParseError&) {
      throw;
    } catch (const Error& e) {
      throw ParseError(file_, a.line, "DataArray '" + v.name + "' (data at byte offset " + std::to_string(where) + "): " + e.what());
    }
    const std::size_t w = scalar_size(v.type);
    if (bytes.size() % w != 0) fail(a, "DataArray '" + v.name + "' has " + std::to_string(bytes.size()) + " bytes, not a multiple of " + std::to_string(w));
    if (scalar_is_float(v.type)) decode_scalars(bytes.data(), bytes.size() / w, v.type, big_, v.d);
    else decode_ints(bytes.data(), bytes.size() / w, v.type, big_, v.i);
    return v;
  }

  [[nodiscard]] std::size_t hsize() const { return header64_ ? 8 : 4; }
  [[nodiscard]] std::uint64_t word(const char* p) const {
    return header64_ ? load<std::uint64_t>(p, big_) : load<std::uint32_t>(p, big_);
  }
  /// Decompressed sizes beyond this cannot come from this file (zlib's ratio is < 1100).
  [[nodiscard]] std::uint64_t max_bytes() const { return std::max<std::uint64_t>(1 << 20, 1100 * static_cast<std::uint64_t>(d_.size())); }

  /// A block (header + payload) stored as raw bytes at `pos`.
  std::string block_from_raw(std::size_t pos) {
    auto take = [&](std::uint64_t n) -> std::string_view {
      if (n > d_.size() - pos) throw Error("needs " + std::to_string(n) + " bytes, only " + std::to_string(d_.size() - pos) + " left (truncated)");
      const auto s = d_.substr(pos, n);
      pos += n;
      return s;
    };
    if (!zlib_) {
      const auto n = word(take(hsize()).data());
      return std::string(take(n));
    }
    const auto h = take(3 * hsize());
    const auto nblocks = word(h.data());
    if (nblocks > (d_.size() - pos) / hsize()) throw Error("compressed block count " + std::to_string(nblocks) + " cannot fit (truncated)");
    const auto sizes = take(nblocks * hsize());
    std::vector<std::uint64_t> cs(nblocks);
    std::uint64_t total = 0;
    for (std::size_t b = 0; b < nblocks; ++b) {
      cs[b] = word(sizes.data() + b * hsize());
      if (cs[b] > d_.size()) throw Error("compressed block size past the end of the file");
      total += cs[b];
    }
    const auto payload = take(total);
    return inflate_blocks(h, cs, payload);
  }

  /// A block stored as base64 at `pos` (header and payload encoded together or apart).
  std::string block_from_base64(std::string_view text, std::size_t pos) {
    std::string out;
    pos = base64_decode(text, pos, hsize(), out);
    if (out.size() < hsize()) throw Error("truncated base64 block header");
    if (!zlib_) {
      const auto n = word(out.data());
      if (n > text.size()) throw Error("block size " + std::to_string(n) + " is larger than the file");
      base64_decode(text, pos, hsize() + n, out);
      if (out.size() < hsize() + n) throw Error("base64 data shorter than its header says (truncated)");
      return out.substr(hsize(), n);
    }
    pos = base64_decode(text, pos, 3 * hsize(), out);
    if (out.size() < 3 * hsize()) throw Error("truncated compressed block header");
    const auto nblocks = word(out.data());
    if (nblocks > text.size() / hsize()) throw Error("compressed block count " + std::to_string(nblocks) + " cannot fit (truncated)");
    const std::size_t hbytes = (3 + nblocks) * hsize();
    pos = base64_decode(text, pos, hbytes, out);
    if (out.size() < hbytes) throw Error("truncated compressed block header");
    std::vector<std::uint64_t> cs(nblocks);
    std::uint64_t total = 0;
    for (std::size_t b = 0; b < nblocks; ++b) {
      cs[b] = word(out.data() + (3 + b) * hsize());
      if (cs[b] > text.size()) throw Error("compressed block size past the end of the file");
      total += cs[b];
    }
    base64_decode(text, pos, hbytes + total, out);
    if (out.size() < hbytes + total) throw Error("base64 data shorter than its header says (truncated)");
    const std::string header = out.substr(0, 3 * hsize());
    return inflate_blocks(header, cs, std::string_view(out).substr(hbytes, total));
  }

  std::string inflate_blocks(std::string_view header, const std::vector<std::uint64_t>& cs, std::string_view payload) {
    const auto nblocks = word(header.data());
    const auto bsize = word(header.data() + hsize());
    const auto last = word(header.data() + 2 * hsize());
    if (nblocks == 0) return {};
    const std::uint64_t last_size = last == 0 ? bsize : last;
    if (last_size > bsize) throw Error("last block size " + std::to_string(last_size) + " exceeds the block size");
    if (bsize > max_bytes() || (nblocks - 1) > max_bytes() / std::max<std::uint64_t>(bsize, 1))
      throw Error("uncompressed size is implausibly large for this file");
    const std::uint64_t total = (nblocks - 1) * bsize + last_size;
    if (total > max_bytes()) throw Error("uncompressed size is implausibly large for this file");
    std::string out(total, '\0');
    std::size_t in = 0, at = 0;
    for (std::size_t b = 0; b < nblocks; ++b) {
      const std::uint64_t want = b + 1 == nblocks ? last_size : bsize;
      uLongf got = static_cast<uLongf>(want);
      const int rc = uncompress(reinterpret_cast<Bytef*>(out.data() + at), &got,
                                reinterpret_cast<const Bytef*>(payload.data() + in), static_cast<uLong>(cs[b]));
      if (rc != Z_OK || got != want)
        throw Error("zlib block " + std::to_string(b) + " is corrupt (" + (rc == Z_OK ? "wrong size" : zError(rc)) + ")");
      in += cs[b];
      at += want;
    }
    return out;
  }

  const std::string& file_;
  std::string_view d_;
  XmlParser xml_;
  bool big_ = false, header64_ = false, zlib_ = false;
};

// ---- writer ----

constexpr bool kNativeBig = std::endian::native == std::endian::big;
constexpr std::size_t kBlock = 1 << 15;

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

class VtuWriter {
 public:
  VtuWriter(const HexMesh& m, Sink& out, const WriteOptions& o)
      : m_(m), out_(out), binary_(o.binary || o.compress), zlib_(o.compress), layout_(o.vtu_binary) {}

  void write() {
    out_ << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\""
         << (kNativeBig ? "BigEndian" : "LittleEndian") << "\" header_type=\"UInt64\""
         << (zlib_ ? " compressor=\"vtkZLibDataCompressor\"" : "") << ">\n  <UnstructuredGrid>\n"
         << "    <Piece NumberOfPoints=\"" << static_cast<std::uint64_t>(m_.n_vertices()) << "\" NumberOfCells=\""
         << static_cast<std::uint64_t>(m_.n_hexes()) << "\">\n";
    section("PointData", m_.vertex_attributes());
    section("CellData", m_.hex_attributes());
    out_ << "      <Points>\n";
    {
      std::string b;
      for (const Vec3& p : m_.points())
        for (int i = 0; i < 3; ++i) store<double>(b, p[i], kNativeBig);
      array("Float64", "Points", 3, b, [&] {
        for (const Vec3& p : m_.points()) out_ << p.x << ' ' << p.y << ' ' << p.z << '\n';
      });
    }
    out_ << "      </Points>\n      <Cells>\n";
    {
      std::string b;
      for (const HexCell& h : m_.cells())
        for (auto v : h) store<std::int64_t>(b, static_cast<std::int64_t>(v), kNativeBig);
      array("Int64", "connectivity", 1, b, [&] {
        for (const HexCell& h : m_.cells())
          for (int k = 0; k < 8; ++k) out_ << h[k] << (k == 7 ? '\n' : ' ');
      });
      b.clear();
      for (std::size_t c = 0; c < m_.n_hexes(); ++c) store<std::int64_t>(b, static_cast<std::int64_t>(8 * (c + 1)), kNativeBig);
      array("Int64", "offsets", 1, b, [&] {
        for (std::size_t c = 0; c < m_.n_hexes(); ++c) out_ << static_cast<std::uint64_t>(8 * (c + 1)) << '\n';
      });
      b.assign(m_.n_hexes(), static_cast<char>(12));
      array("UInt8", "types", 1, b, [&] {
        for (std::size_t c = 0; c < m_.n_hexes(); ++c) out_ << "12\n";
      });
    }
    out_ << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n";
    if (!appended_.empty()) {
      out_ << "  <AppendedData encoding=\"" << (layout_ == VtuBinary::AppendedBase64 ? "base64" : "raw") << "\">\n   _";
      out_.raw(appended_);
      out_ << "\n  </AppendedData>\n";
    }
    out_ << "</VTKFile>\n";
  }

 private:
  void section(const char* name, const AttributeSet& set) {
    if (set.empty()) return;
    out_ << "      <" << name << ">\n";
    for (const Attribute& a : set.all()) {
      std::visit(
          [&](const auto& v) {
            using T = typename std::decay_t<decltype(v)>::value_type;
            std::string b;
            for (const T x : v) store<T>(b, x, kNativeBig);
            const auto k = static_cast<std::size_t>(a.components);
            array(a.is_int() ? "Int32" : "Float64", a.name, a.components, b, [&] {
              for (std::size_t i = 0; i < v.size(); ++i) out_ << v[i] << ((i + 1) % k == 0 ? '\n' : ' ');
            });
          },
          a.values);
    }
    out_ << "      </" << name << ">\n";
  }

  /// The block of one array as stored: header words then payload, or zlib blocks.
  [[nodiscard]] std::pair<std::string, std::string> block(const std::string& bytes) const {
    std::string header, payload;
    if (!zlib_) {
      store<std::uint64_t>(header, bytes.size(), kNativeBig);
      return {header, bytes};
    }
    const std::size_t nblocks = (bytes.size() + kBlock - 1) / kBlock;
    store<std::uint64_t>(header, nblocks, kNativeBig);
    store<std::uint64_t>(header, kBlock, kNativeBig);
    store<std::uint64_t>(header, nblocks ? bytes.size() - (nblocks - 1) * kBlock : 0, kNativeBig);
    std::string buf;
    for (std::size_t b = 0; b < nblocks; ++b) {
      const std::size_t n = std::min(kBlock, bytes.size() - b * kBlock);
      uLongf cap = compressBound(static_cast<uLong>(n));
      buf.resize(cap);
      if (compress2(reinterpret_cast<Bytef*>(buf.data()), &cap, reinterpret_cast<const Bytef*>(bytes.data() + b * kBlock),
                    static_cast<uLong>(n), Z_DEFAULT_COMPRESSION) != Z_OK)
        throw Error("zlib compression failed");
      store<std::uint64_t>(header, cap, kNativeBig);
      payload.append(buf.data(), cap);
    }
    return {header, payload};
  }

  template <class Ascii>
  void array(const char* type, const std::string& name, int comps, const std::string& bytes, Ascii&& ascii) {
    out_ << "        <DataArray type=\"" << type << "\" Name=\"" << xml_escape(name) << "\" NumberOfComponents=\""
         << static_cast<std::int64_t>(comps) << "\" format=\"";
    if (!binary_) {
      out_ << "ascii\">\n";
      ascii();
      out_ << "        </DataArray>\n";
      return;
    }
    const auto [header, payload] = block(bytes);
    if (layout_ == VtuBinary::Inline) {
      // As VTK does: one base64 stream for header+data when uncompressed, two when compressed.
      std::string text;
      if (zlib_) {
        base64_encode(header, text);
        base64_encode(payload, text);
      } else {
        base64_encode(header + payload, text);
      }
      out_ << "binary\">\n          " << text << "\n        </DataArray>\n";
      return;
    }
    out_ << "appended\" offset=\"" << static_cast<std::uint64_t>(appended_.size()) << "\"/>\n";
    if (layout_ == VtuBinary::AppendedBase64) {
      if (zlib_) {
        base64_encode(header, appended_);
        base64_encode(payload, appended_);
      } else {
        base64_encode(header + payload, appended_);
      }
    } else {
      appended_ += header;
      appended_ += payload;
    }
  }

  const HexMesh& m_;
  Sink& out_;
  bool binary_, zlib_;
  VtuBinary layout_;
  std::string appended_;
};

}  // namespace

RawMesh read_vtu(const std::string& path, std::string_view data) { return VtuReader(path, data).read(); }

void write_vtu(const HexMesh& mesh, Sink& out, const WriteOptions& options) { VtuWriter(mesh, out, options).write(); }

}  // namespace hexdual::io
