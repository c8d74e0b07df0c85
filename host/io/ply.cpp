// PLY reading (ascii, binary little/big endian) and writing (ascii, binary little endian).
// Format: "ply", "format <ascii|binary_little_endian|binary_big_endian> 1.0", then
// "element NAME COUNT" each followed by its "property TYPE NAME" or
// "property list COUNT_TYPE ITEM_TYPE NAME" lines, "comment"/"obj_info" lines, "end_header";
// then the elements' records in header order.
#include "host/io/ply.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string_view>

#include "host/core/atomic_file.hpp"
#include "host/core/error.hpp"
#include "host/io/io_util.hpp"

namespace dualmap {

namespace {

enum class PType { i8, u8, i16, u16, i32, u32, f32, f64 };

int type_size(PType t) {
  switch (t) {
    case PType::i8: case PType::u8: return 1;
    case PType::i16: case PType::u16: return 2;
    case PType::i32: case PType::u32: case PType::f32: return 4;
    case PType::f64: return 8;
  }
  return 0;
}

bool is_integer(PType t) { return t != PType::f32 && t != PType::f64; }

bool parse_type(const std::string& s, PType& t) {
  static const std::pair<const char*, PType> names[] = {
      {"char", PType::i8},    {"int8", PType::i8},    {"uchar", PType::u8},   {"uint8", PType::u8},
      {"short", PType::i16},  {"int16", PType::i16},  {"ushort", PType::u16}, {"uint16", PType::u16},
      {"int", PType::i32},    {"int32", PType::i32},  {"uint", PType::u32},   {"uint32", PType::u32},
      {"float", PType::f32},  {"float32", PType::f32}, {"double", PType::f64}, {"float64", PType::f64}};
  for (const auto& [n, v] : names)
    if (s == n) return t = v, true;
  return false;
}

struct Property {
  std::string name;
  PType type = PType::f32;
  bool list = false;
  PType count_type = PType::u8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
};

enum class Format { ascii, little, big };

/// Reads values one by one from the data section, as text tokens or binary bytes.
class Cursor {
 public:
  Cursor(const std::string& name, const std::vector<uint8_t>& bytes, size_t pos, Format f)
      : name_(name), bytes_(bytes), pos_(pos), format_(f) {}

  double read(PType t) {
    return format_ == Format::ascii ? read_text(t) : read_binary(t);
  }
  size_t remaining() const { return bytes_.size() - pos_; }

 private:
  double read_text(PType t) {
    const auto* text = reinterpret_cast<const char*>(bytes_.data());
    auto space = [&](size_t k) { return text[k] == ' ' || text[k] == '\t' || text[k] == '\r' || text[k] == '\n'; };
    while (pos_ < bytes_.size() && space(pos_)) ++pos_;
    const size_t start = pos_;
    while (pos_ < bytes_.size() && !space(pos_)) ++pos_;
    if (start == pos_) throw Error(name_, "ascii data ends early (truncated file)");
    const std::string_view tok(text + start, pos_ - start);
    double v = 0;
    float f = 0;
    bool ok = t == PType::f32 ? io::parse_number(tok, f) : io::parse_number(tok, v);
    if (t == PType::f32) v = f;  // parsed as float directly: no double rounding
    if (ok && is_integer(t)) {
      const double lo[] = {-128, 0, -32768, 0, -2147483648.0, 0};
      const double hi[] = {127, 255, 32767, 65535, 2147483647.0, 4294967295.0};
      const int k = static_cast<int>(t);
      ok = v == std::floor(v) && v >= lo[k] && v <= hi[k];
    }
    if (!ok) throw Error(name_, "'" + io::excerpt(tok) + "' is not a valid value in the ascii data");
    return v;
  }

  template <typename T>
  T load() {
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    if (format_ == Format::big && sizeof v > 1) {
      uint8_t b[sizeof v];
      std::memcpy(b, &v, sizeof v);
      std::reverse(b, b + sizeof v);
      std::memcpy(&v, b, sizeof v);
    }
    pos_ += sizeof v;
    return v;
  }

  double read_binary(PType t) {
    if (remaining() < static_cast<size_t>(type_size(t)))
      throw Error(name_, "binary data ends early (truncated file)");
    switch (t) {
      case PType::i8: return load<int8_t>();
      case PType::u8: return load<uint8_t>();
      case PType::i16: return load<int16_t>();
      case PType::u16: return load<uint16_t>();
      case PType::i32: return load<int32_t>();
      case PType::u32: return load<uint32_t>();
      case PType::f32: return load<float>();
      case PType::f64: return load<double>();
    }
    return 0;
  }

  const std::string& name_;
  const std::vector<uint8_t>& bytes_;
  size_t pos_;
  Format format_;
};

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  size_t data_start = 0;
};

Header parse_header(const std::string& name, const std::vector<uint8_t>& bytes) {
  Header h;
  size_t pos = 0, line_no = 0;
  bool have_format = false, done = false;
  while (!done) {
    if (pos >= bytes.size()) throw Error(name, "no end_header line: not a PLY file or header truncated");
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    if (end - pos > 65536) throw Error(name, "header line longer than 64 KiB: not a PLY file");
    const std::string line(reinterpret_cast<const char*>(bytes.data()) + pos, end - pos);
    pos = end < bytes.size() ? end + 1 : end;
    ++line_no;
    const auto toks = io::split_tokens(line);
    if (line_no == 1) {
      if (toks.size() != 1 || toks[0] != "ply") throw Error(name, "does not start with 'ply': not a PLY file");
      continue;
    }
    if (toks.empty() || toks[0] == "comment" || toks[0] == "obj_info") continue;
    const std::string key(toks[0]);
    auto bad = [&](const std::string& why) {
      return Error(name, "header line " + std::to_string(line_no) + " '" + io::excerpt(line, 60) + "': " + why);
    };
    if (key == "format") {
      if (toks.size() != 3) throw bad("expected 'format ENCODING 1.0'");
      if (toks[1] == "ascii") h.format = Format::ascii;
      else if (toks[1] == "binary_little_endian") h.format = Format::little;
      else if (toks[1] == "binary_big_endian") h.format = Format::big;
      else throw bad("unknown encoding");
      have_format = true;
    } else if (key == "element") {
      uint64_t count = 0;
      if (toks.size() != 3 || !io::parse_number(toks[2], count)) throw bad("expected 'element NAME COUNT'");
      h.elements.push_back({std::string(toks[1]), count, {}});
    } else if (key == "property") {
      if (h.elements.empty()) throw bad("property before any element");
      Property p;
      if (toks.size() == 5 && toks[1] == "list") {
        p.list = true;
        if (!parse_type(std::string(toks[2]), p.count_type) || !is_integer(p.count_type) ||
            !parse_type(std::string(toks[3]), p.type))
          throw bad("unknown or non-integer list types");
        p.name = std::string(toks[4]);
      } else if (toks.size() == 3) {
        if (!parse_type(std::string(toks[1]), p.type)) throw bad("unknown property type");
        p.name = std::string(toks[2]);
      } else {
        throw bad("expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      h.elements.back().props.push_back(p);
    } else if (key == "end_header") {
      done = true;
    } else {
      throw bad("unknown keyword");
    }
  }
  if (!have_format) throw Error(name, "header has no format line");
  h.data_start = pos;
  return h;
}

int find_prop(const Element& e, std::initializer_list<const char*> names) {
  for (size_t i = 0; i < e.props.size(); ++i)
    for (const char* n : names)
      if (e.props[i].name == n) return static_cast<int>(i);
  return -1;
}

/// A colour channel as uchar: integers clamped to 0..255, floats in [0, 1] scaled; NaN is 0
/// (std::clamp passes NaN through, and casting NaN to an integer is undefined).
uint8_t to_colour(double v, PType t) {
  if (!is_integer(t)) v = std::round(v * 255.0);
  if (!(v > 0.0)) return 0;
  return static_cast<uint8_t>(std::min(v, 255.0));
}

}  // namespace

PlyMesh parse_ply(const std::string& name, const std::vector<uint8_t>& bytes) {
  const Header h = parse_header(name, bytes);
  const size_t remaining = bytes.size() - h.data_start;
  // Every scalar needs its size in binary, or a character and a separator in ascii: check
  // the declared counts against the file size before allocating anything.
  size_t min_bytes = 0;
  for (const Element& e : h.elements) {
    size_t per = 0;
    for (const Property& p : e.props) per += type_size(p.list ? p.count_type : p.type);
    if (h.format == Format::ascii) per = e.props.size();
    size_t need = 0;
    if (!io::checked_mul(std::max<size_t>(per, 1), e.count, need) || need > remaining + 1 ||
        (min_bytes += need) > remaining + 1)
      throw Error(name, "element " + e.name + " declares " + std::to_string(e.count) +
                            " records, more than the file's " + std::to_string(remaining) +
                            " data bytes can hold");
  }
  PlyMesh m;
  Cursor cur(name, bytes, h.data_start, h.format);
  bool have_vertex = false, have_face = false;
  for (const Element& e : h.elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, ir = -1, ig = -1, ib = -1, iv = -1, iseg = -1;
    // A second vertex or face element would mix arrays with and without colours / segments.
    if ((is_vertex && have_vertex) || (is_face && have_face))
      throw Error(name, "element " + e.name + " appears twice");
    have_face |= is_face;
    if (is_vertex) {
      have_vertex = true;
      ix = find_prop(e, {"x"}), iy = find_prop(e, {"y"}), iz = find_prop(e, {"z"});
      if (ix < 0 || iy < 0 || iz < 0) throw Error(name, "element vertex lacks x, y or z");
      ir = find_prop(e, {"red", "r"}), ig = find_prop(e, {"green", "g"}), ib = find_prop(e, {"blue", "b"});
      if (ir < 0 || ig < 0 || ib < 0) ir = ig = ib = -1;
      for (int k : {ix, iy, iz, ir, ig, ib})
        if (k >= 0 && e.props[k].list) throw Error(name, "vertex property " + e.props[k].name + " is a list");
      m.vertices.reserve(3 * e.count);
      if (ir >= 0) m.colours.reserve(3 * e.count);
    }
    if (is_face) {
      iv = find_prop(e, {"vertex_indices", "vertex_index"});
      if (iv < 0 || !e.props[iv].list || !is_integer(e.props[iv].type))
        throw Error(name, "element face lacks an integer list vertex_indices");
      iseg = find_prop(e, {"segment"});
      if (iseg >= 0 && (e.props[iseg].list || !is_integer(e.props[iseg].type)))
        throw Error(name, "face property segment must be one integer");
      m.faces.reserve(3 * e.count);
      if (iseg >= 0) m.face_segment.reserve(e.count);
    }
    std::vector<double> scalars(e.props.size());
    std::vector<uint32_t> poly;
    for (uint64_t r = 0; r < e.count; ++r) {
      poly.clear();
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (!p.list) {
          scalars[k] = cur.read(p.type);
          continue;
        }
        const double n = cur.read(p.count_type);
        if (n < 0 || n > static_cast<double>(cur.remaining()) + 1)
          throw Error(name, "list " + p.name + " of " + e.name + " " + std::to_string(r) +
                                " has an impossible length " + std::to_string(n));
        for (uint64_t j = 0; j < static_cast<uint64_t>(n); ++j) {
          const double v = cur.read(p.type);
          if (static_cast<int>(k) == iv) {
            if (v < 0 || v >= 4294967296.0) throw Error(name, "face " + std::to_string(r) + " has a negative vertex index");
            poly.push_back(static_cast<uint32_t>(v));
          }
        }
      }
      if (is_vertex) {
        for (int k : {ix, iy, iz}) m.vertices.push_back(static_cast<float>(scalars[k]));
        if (ir >= 0)
          for (int k : {ir, ig, ib}) m.colours.push_back(to_colour(scalars[k], e.props[k].type));
      } else if (is_face) {
        if (poly.size() < 3)
          throw Error(name, "face " + std::to_string(r) + " has " + std::to_string(poly.size()) +
                                " vertices (at least 3 needed)");
        for (size_t j = 1; j + 1 < poly.size(); ++j) {  // triangle fan
          m.faces.insert(m.faces.end(), {poly[0], poly[j], poly[j + 1]});
          if (iseg >= 0) {
            if (!(scalars[iseg] >= -2147483648.0 && scalars[iseg] <= 2147483647.0))
              throw Error(name, "face " + std::to_string(r) + " has a segment id outside int32");
            m.face_segment.push_back(static_cast<int32_t>(scalars[iseg]));
          }
        }
      }
    }
  }
  if (!have_vertex) throw Error(name, "has no vertex element");
  for (size_t i = 0; i < m.faces.size(); ++i)
    if (m.faces[i] >= m.vertex_count())
      throw Error(name, "face " + std::to_string(i / 3) + " uses vertex " + std::to_string(m.faces[i]) +
                            " of " + std::to_string(m.vertex_count()));
  return m;
}

PlyMesh read_ply(const std::string& path) { return parse_ply(path, io::read_file_bytes(path)); }

std::vector<uint8_t> format_ply(const PlyMesh& m, PlyEncoding encoding, const std::string& name) {
  const size_t nv = m.vertex_count(), nf = m.face_count();
  if (m.vertices.size() != 3 * nv) throw Error(name, "vertices is not a multiple of 3");
  if (!m.colours.empty() && m.colours.size() != 3 * nv)
    throw Error(name, "colours has " + std::to_string(m.colours.size()) + " values for " + std::to_string(nv) + " vertices");
  if (m.faces.size() != 3 * nf) throw Error(name, "faces is not a multiple of 3");
  if (!m.face_segment.empty() && m.face_segment.size() != nf)
    throw Error(name, "face_segment has " + std::to_string(m.face_segment.size()) + " values for " + std::to_string(nf) + " faces");
  if (nv > 2147483647u) throw Error(name, "too many vertices for int indices");
  for (uint32_t f : m.faces)
    if (f >= nv) throw Error(name, "face index " + std::to_string(f) + " out of range (" + std::to_string(nv) + " vertices)");
  const bool colour = !m.colours.empty(), segment = !m.face_segment.empty();
  std::string hdr = std::string("ply\nformat ") +
                    (encoding == PlyEncoding::ascii ? "ascii" : "binary_little_endian") +
                    " 1.0\ncomment written by dualmap\nelement vertex " + std::to_string(nv) +
                    "\nproperty float x\nproperty float y\nproperty float z\n";
  if (colour) hdr += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (nf > 0) {
    hdr += "element face " + std::to_string(nf) + "\nproperty list uchar int vertex_indices\n";
    if (segment) hdr += "property int segment\n";
  }
  hdr += "end_header\n";
  std::vector<uint8_t> out(hdr.begin(), hdr.end());
  auto put = [&](const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out.insert(out.end(), b, b + n);
  };
  auto text = [&](const std::string& s) { out.insert(out.end(), s.begin(), s.end()); };
  static_assert(std::endian::native == std::endian::little);
  for (size_t i = 0; i < nv; ++i) {
    if (encoding == PlyEncoding::binary_little_endian) {
      put(&m.vertices[3 * i], 12);
      if (colour) put(&m.colours[3 * i], 3);
    } else {
      std::string line = io::format_float(m.vertices[3 * i]);
      line.append(" ").append(io::format_float(m.vertices[3 * i + 1]));
      line.append(" ").append(io::format_float(m.vertices[3 * i + 2]));
      if (colour)
        for (int k = 0; k < 3; ++k) line.append(" ").append(std::to_string(m.colours[3 * i + k]));
      text(line.append("\n"));
    }
  }
  for (size_t f = 0; f < nf; ++f) {
    if (encoding == PlyEncoding::binary_little_endian) {
      const uint8_t three = 3;
      put(&three, 1);
      const int32_t idx[3] = {static_cast<int32_t>(m.faces[3 * f]), static_cast<int32_t>(m.faces[3 * f + 1]),
                              static_cast<int32_t>(m.faces[3 * f + 2])};
      put(idx, 12);
      if (segment) put(&m.face_segment[f], 4);
    } else {
      std::string line = "3";
      for (int k = 0; k < 3; ++k) line.append(" ").append(std::to_string(m.faces[3 * f + k]));
      if (segment) line.append(" ").append(std::to_string(m.face_segment[f]));
      text(line.append("\n"));
    }
  }
  return out;
}

void write_ply(const std::string& path, const PlyMesh& mesh, PlyEncoding encoding) {
  const std::vector<uint8_t> bytes = format_ply(mesh, encoding, path);
  write_file_atomic(path, [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace dualmap
