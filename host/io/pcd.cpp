// PCD header parsing and formatting, and the three data encodings.
// Format (PCL's pcd_file_format): text header lines VERSION FIELDS SIZE TYPE COUNT WIDTH
// HEIGHT VIEWPOINT POINTS DATA (COUNT and VIEWPOINT optional, '#' comments), then the data:
//  ascii             one line per point, COUNT values per field, fields in header order;
//  binary            the packed little-endian point records, WIDTH*HEIGHT of them;
//  binary_compressed uint32 compressed size, uint32 uncompressed size, then LZF of the data
//                    transposed to structure-of-arrays (all points' field 0, then field 1...).
#include "host/io/pcd.hpp"

#include <lzf.h>

#include <bit>
#include <charconv>
#include <limits>
#include <type_traits>
#include <cmath>
#include <cstring>
#include <map>
#include <string_view>

#include "host/core/atomic_file.hpp"
#include "host/core/error.hpp"
#include "host/io/io_util.hpp"

static_assert(std::endian::native == std::endian::little, "PCD data is little-endian");

namespace dualmap {

using io::excerpt;
using io::split_tokens;

const char* pcd_encoding_name(PcdEncoding e) {
  switch (e) {
    case PcdEncoding::ascii: return "ascii";
    case PcdEncoding::binary: return "binary";
    case PcdEncoding::binary_compressed: return "binary_compressed";
  }
  return "?";
}

PcdEncoding parse_pcd_encoding(const std::string& name, const std::string& subject) {
  if (name == "ascii") return PcdEncoding::ascii;
  if (name == "binary") return PcdEncoding::binary;
  if (name == "binary_compressed") return PcdEncoding::binary_compressed;
  throw Error(subject, "unknown PCD encoding '" + name + "' (ascii, binary, binary_compressed)");
}

size_t PcdCloud::point_bytes() const {
  size_t n = 0;
  for (const PcdField& f : fields) n += f.bytes();
  return n;
}

int PcdCloud::field_index(const std::string& name) const {
  for (size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == name) return static_cast<int>(i);
  return -1;
}

size_t PcdCloud::field_offset(int f) const {
  size_t off = 0;
  for (int i = 0; i < f; ++i) off += fields[i].bytes();
  return off;
}

namespace {

template <typename T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <typename T>
void store_saturated(uint8_t* p, double v) {
  T t;
  if constexpr (std::is_floating_point_v<T>) {
    t = static_cast<T>(v);
  } else {
    const double lo = static_cast<double>(std::numeric_limits<T>::min());
    const double hi = static_cast<double>(std::numeric_limits<T>::max());
    t = std::isnan(v) ? T(0) : v <= lo ? std::numeric_limits<T>::min()
                              : v >= hi ? std::numeric_limits<T>::max() : static_cast<T>(v);
  }
  std::memcpy(p, &t, sizeof t);
}

double load_as_double(const PcdField& f, const uint8_t* p) {
  switch (f.type) {
    case 'F': return f.size == 4 ? load<float>(p) : load<double>(p);
    case 'U':
      switch (f.size) {
        case 1: return load<uint8_t>(p);
        case 2: return load<uint16_t>(p);
        case 4: return load<uint32_t>(p);
        default: return static_cast<double>(load<uint64_t>(p));
      }
    default:
      switch (f.size) {
        case 1: return load<int8_t>(p);
        case 2: return load<int16_t>(p);
        case 4: return load<int32_t>(p);
        default: return static_cast<double>(load<int64_t>(p));
      }
  }
}

}  // namespace

double PcdCloud::value(size_t i, int f, int element) const {
  const PcdField& fd = fields[f];
  return load_as_double(fd, data.data() + i * point_bytes() + field_offset(f) +
                                static_cast<size_t>(element) * fd.size);
}

void PcdCloud::set_value(size_t i, int f, int element, double v) {
  const PcdField& fd = fields[f];
  uint8_t* p = data.data() + i * point_bytes() + field_offset(f) +
               static_cast<size_t>(element) * fd.size;
  switch (fd.type) {
    case 'F': return fd.size == 4 ? store_saturated<float>(p, v) : store_saturated<double>(p, v);
    case 'U':
      switch (fd.size) {
        case 1: return store_saturated<uint8_t>(p, v);
        case 2: return store_saturated<uint16_t>(p, v);
        case 4: return store_saturated<uint32_t>(p, v);
        default: return store_saturated<uint64_t>(p, v);
      }
    default:
      switch (fd.size) {
        case 1: return store_saturated<int8_t>(p, v);
        case 2: return store_saturated<int16_t>(p, v);
        case 4: return store_saturated<int32_t>(p, v);
        default: return store_saturated<int64_t>(p, v);
      }
  }
}

// ---------------------------------------------------------------- header

namespace {

uint64_t header_uint(const std::string& name, const std::string& key, const std::string& tok,
                     uint64_t max) {
  uint64_t v = 0;
  if (!io::parse_number(tok, v) || v > max)
    throw Error(name, key + " must be an integer in [0, " + std::to_string(max) + "], got '" +
                          excerpt(tok) + "'");
  return v;
}

/// Checks the header's internal consistency (shared by the reader and the writer).
void check_fields(const std::string& name, const std::vector<PcdField>& fields) {
  if (fields.empty()) throw Error(name, "FIELDS lists no field");
  for (const PcdField& f : fields) {
    const bool ok = (f.type == 'F' && (f.size == 4 || f.size == 8)) ||
                    ((f.type == 'U' || f.type == 'I') &&
                     (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8));
    if (!ok)
      throw Error(name, "field '" + f.name + "' has unsupported TYPE " + std::string(1, f.type) +
                            " with SIZE " + std::to_string(f.size) +
                            " (F: 4 or 8, U/I: 1, 2, 4 or 8)");
    if (f.count < 1 || f.count > (1 << 20))
      throw Error(name, "field '" + f.name + "' has COUNT " + std::to_string(f.count) +
                            " (must be 1 to 1048576)");
  }
}

struct Header {
  PcdCloud cloud;
  size_t data_start = 0;  ///< byte offset of the data
  uint64_t points = 0;
};

Header parse_header(const std::string& name, const std::vector<uint8_t>& bytes) {
  Header h;
  PcdCloud& c = h.cloud;
  c.viewpoint_in_header = false;
  std::map<std::string, std::vector<std::string>> seen;
  size_t pos = 0;
  bool have_data = false;
  while (pos < bytes.size() && !have_data) {
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    if (end - pos > 1 << 20) throw Error(name, "header line longer than 1 MiB: not a PCD file");
    std::string line(reinterpret_cast<const char*>(bytes.data()) + pos, end - pos);
    pos = end < bytes.size() ? end + 1 : end;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      c.comments.push_back(line);
      continue;
    }
    const auto toks = split_tokens(line);
    if (toks.empty()) continue;
    const std::string key(toks[0]);
    static const char* known[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                  "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    bool ok = false;
    for (const char* k : known) ok |= key == k;
    if (!ok) throw Error(name, "bad header line '" + excerpt(line, 60) + "'");
    if (seen.count(key)) throw Error(name, "header line " + key + " appears twice");
    seen[key] = std::vector<std::string>(toks.begin() + 1, toks.end());
    have_data = key == "DATA";
  }
  if (!have_data) throw Error(name, "no DATA line: not a PCD file or header truncated");
  h.data_start = pos;
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS"})
    if (!seen.count(k)) throw Error(name, std::string("header has no ") + k + " line");

  if (seen.count("VERSION")) {
    if (seen["VERSION"].size() != 1) throw Error(name, "VERSION needs one value");
    c.version = std::string(seen["VERSION"][0]);
  }
  const auto& names = seen["FIELDS"];
  const size_t n = names.size();
  auto per_field = [&](const char* key) -> const std::vector<std::string>& {
    const auto& v = seen[key];
    if (v.size() != n)
      throw Error(name, std::string(key) + " has " + std::to_string(v.size()) +
                            " entries but FIELDS has " + std::to_string(n));
    return v;
  };
  const auto& sizes = per_field("SIZE");
  const auto& types = per_field("TYPE");
  const bool have_count = seen.count("COUNT") > 0;
  c.fields.resize(n);
  for (size_t i = 0; i < n; ++i) {
    PcdField& f = c.fields[i];
    f.name = std::string(names[i]);
    if (types[i].size() != 1) throw Error(name, "bad TYPE '" + excerpt(types[i]) + "'");
    f.type = types[i][0];
    f.size = static_cast<int>(header_uint(name, "SIZE", sizes[i], 8));
    f.count = have_count ? static_cast<int>(header_uint(name, "COUNT", per_field("COUNT")[i],
                                                         1u << 30))
                         : 1;
  }
  check_fields(name, c.fields);

  auto single = [&](const char* key) -> const std::string& {
    if (seen[key].size() != 1) throw Error(name, std::string(key) + " needs exactly one value");
    return seen[key][0];
  };
  c.width = static_cast<uint32_t>(header_uint(name, "WIDTH", single("WIDTH"), UINT32_MAX));
  c.height = seen.count("HEIGHT")
                 ? static_cast<uint32_t>(header_uint(name, "HEIGHT", single("HEIGHT"), UINT32_MAX))
                 : 1;
  h.points = header_uint(name, "POINTS", single("POINTS"), UINT64_MAX);
  if (h.points != c.points())
    throw Error(name, "POINTS " + std::to_string(h.points) + " != WIDTH * HEIGHT (" +
                          std::to_string(c.width) + " * " + std::to_string(c.height) + ")");
  if (seen.count("VIEWPOINT")) {
    const auto& vp = seen["VIEWPOINT"];
    if (vp.size() != 7) throw Error(name, "VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)");
    for (size_t i = 0; i < 7; ++i)
      if (!io::parse_number(vp[i], c.viewpoint[i]) || !std::isfinite(c.viewpoint[i]))
        throw Error(name, "VIEWPOINT value '" + excerpt(vp[i]) + "' is not a finite number");
    const double qn = std::abs(c.viewpoint[3]) + std::abs(c.viewpoint[4]) +
                      std::abs(c.viewpoint[5]) + std::abs(c.viewpoint[6]);
    if (qn == 0) throw Error(name, "VIEWPOINT quaternion is all zero");
    c.viewpoint_in_header = true;
  }
  const std::string data(single("DATA"));
  if (data == "ascii") c.encoding = PcdEncoding::ascii;
  else if (data == "binary") c.encoding = PcdEncoding::binary;
  else if (data == "binary_compressed") c.encoding = PcdEncoding::binary_compressed;
  else throw Error(name, "unknown DATA encoding '" + excerpt(data) + "'");
  return h;
}

// ---------------------------------------------------------------- data

void read_ascii(const std::string& name, const std::vector<uint8_t>& bytes, Header& h) {
  PcdCloud& c = h.cloud;
  size_t values_per_point = 0;
  for (const PcdField& f : c.fields) values_per_point += static_cast<size_t>(f.count);
  const size_t remaining = bytes.size() - h.data_start;
  // Every value needs at least one character and one separator.
  size_t min_chars = 0;
  if (!io::checked_mul(c.points(), values_per_point, min_chars) || min_chars > remaining + 1)
    throw Error(name, "header declares " + std::to_string(c.points()) +
                          " points, more than the ascii data can hold (" +
                          std::to_string(remaining) + " bytes)");
  c.allocate();
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()) + h.data_start,
                              remaining);
  size_t pos = 0, point = 0, line_no = 0;
  const size_t rec = c.point_bytes();
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const auto toks = split_tokens(line);
    if (toks.empty()) continue;
    if (point == c.points())
      throw Error(name, "more ascii data lines than the " + std::to_string(c.points()) +
                            " points the header declares");
    if (toks.size() != values_per_point)
      throw Error(name, "ascii data line " + std::to_string(line_no) + " has " +
                            std::to_string(toks.size()) + " values, expected " +
                            std::to_string(values_per_point));
    uint8_t* p = c.data.data() + point * rec;
    size_t t = 0;
    for (const PcdField& f : c.fields) {
      for (int e = 0; e < f.count; ++e, ++t, p += f.size) {
        bool ok = true;
        if (f.type == 'F') {
          if (f.size == 4) {
            float v;
            ok = io::parse_number(toks[t], v);
            std::memcpy(p, &v, 4);
          } else {
            double v;
            ok = io::parse_number(toks[t], v);
            std::memcpy(p, &v, 8);
          }
        } else if (f.type == 'U') {
          uint64_t v;
          ok = io::parse_number(toks[t], v) && (f.size == 8 || v < (uint64_t(1) << (8 * f.size)));
          std::memcpy(p, &v, f.size);  // little-endian: the low bytes
        } else {
          int64_t v;
          const int64_t lim = f.size == 8 ? 0 : int64_t(1) << (8 * f.size - 1);
          ok = io::parse_number(toks[t], v) && (f.size == 8 || (v >= -lim && v < lim));
          std::memcpy(p, &v, f.size);
        }
        if (!ok)
          throw Error(name, "ascii data line " + std::to_string(line_no) + ": '" +
                                io::excerpt(toks[t]) + "' is not a valid " +
                                std::string(1, f.type) + std::to_string(f.size) +
                                " value for field '" + f.name + "'");
      }
    }
    ++point;
  }
  if (point != c.points())
    throw Error(name, "ascii data has " + std::to_string(point) + " points, header declares " +
                          std::to_string(c.points()) + " (truncated?)");
}

void read_binary(const std::string& name, const std::vector<uint8_t>& bytes, Header& h) {
  PcdCloud& c = h.cloud;
  size_t need = 0;
  const size_t remaining = bytes.size() - h.data_start;
  if (!io::checked_mul(c.points(), c.point_bytes(), need) || need > remaining)
    throw Error(name, "binary data truncated: header declares " + std::to_string(c.points()) +
                          " points of " + std::to_string(c.point_bytes()) + " bytes, file has " +
                          std::to_string(remaining) + " data bytes");
  c.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(h.data_start),
                bytes.begin() + static_cast<std::ptrdiff_t>(h.data_start + need));
}

/// Structure-of-arrays <-> array-of-structures for binary_compressed.
void transpose(const PcdCloud& c, const uint8_t* in, uint8_t* out, bool to_soa) {
  const size_t n = c.points(), rec = c.point_bytes();
  size_t aos_off = 0, soa_off = 0;
  for (const PcdField& f : c.fields) {
    const size_t fb = f.bytes();
    for (size_t i = 0; i < n; ++i) {
      const size_t a = i * rec + aos_off, s = soa_off + i * fb;
      if (to_soa) std::memcpy(out + s, in + a, fb);
      else std::memcpy(out + a, in + s, fb);
    }
    aos_off += fb;
    soa_off += n * fb;
  }
}

void read_compressed(const std::string& name, const std::vector<uint8_t>& bytes, Header& h) {
  PcdCloud& c = h.cloud;
  const size_t remaining = bytes.size() - h.data_start;
  if (remaining < 8) throw Error(name, "binary_compressed data truncated: no size words");
  const uint8_t* p = bytes.data() + h.data_start;
  const uint32_t csize = load<uint32_t>(p), usize = load<uint32_t>(p + 4);
  size_t need = 0;
  if (!io::checked_mul(c.points(), c.point_bytes(), need) || need != usize)
    throw Error(name, "binary_compressed uncompressed size " + std::to_string(usize) +
                          " != POINTS * point size (" + std::to_string(c.points()) + " * " +
                          std::to_string(c.point_bytes()) + ")");
  if (csize > remaining - 8)
    throw Error(name, "binary_compressed data truncated: compressed size " +
                          std::to_string(csize) + ", file has " +
                          std::to_string(remaining - 8) + " bytes after the size words");
  // An LZF back-reference codes at most 264 bytes in 3, so no valid stream expands more.
  if (usize > 0 && (csize == 0 || usize / 88 > csize + 1))
    throw Error(name, "binary_compressed sizes inconsistent: " + std::to_string(csize) +
                          " compressed bytes cannot hold " + std::to_string(usize));
  if (usize == 0) return;
  std::vector<uint8_t> soa(usize);
  const unsigned got = lzf_decompress(p + 8, csize, soa.data(), usize);
  if (got != usize)
    throw Error(name, "LZF decompression failed: got " + std::to_string(got) + " of " +
                          std::to_string(usize) + " bytes (corrupt data)");
  c.data.resize(usize);
  transpose(c, soa.data(), c.data.data(), false);
}

}  // namespace

PcdCloud parse_pcd(const std::string& name, const std::vector<uint8_t>& bytes) {
  Header h = parse_header(name, bytes);
  switch (h.cloud.encoding) {
    case PcdEncoding::ascii: read_ascii(name, bytes, h); break;
    case PcdEncoding::binary: read_binary(name, bytes, h); break;
    case PcdEncoding::binary_compressed: read_compressed(name, bytes, h); break;
  }
  return std::move(h.cloud);
}

PcdCloud read_pcd(const std::string& path) { return parse_pcd(path, io::read_file_bytes(path)); }

// ---------------------------------------------------------------- writing

namespace {

/// Writes the ascii text of one value at `buf` (at least 32 bytes); returns the end.
char* format_value(const PcdField& f, const uint8_t* p, char* buf) {
  char* const end = buf + 32;
  if (f.type == 'F') {
    const double v = f.size == 4 ? load<float>(p) : load<double>(p);
    if (std::isnan(v)) {
      const char* t = std::signbit(v) ? "-nan" : "nan";
      const size_t n = std::strlen(t);
      std::memcpy(buf, t, n);
      return buf + n;
    }
    // Shortest text that reads back to the same bits.
    return f.size == 4 ? std::to_chars(buf, end, load<float>(p)).ptr
                       : std::to_chars(buf, end, v).ptr;
  }
  if (f.type == 'U') {
    uint64_t v = 0;
    std::memcpy(&v, p, f.size);
    return std::to_chars(buf, end, v).ptr;
  }
  int64_t v = 0;
  switch (f.size) {
    case 1: v = load<int8_t>(p); break;
    case 2: v = load<int16_t>(p); break;
    case 4: v = load<int32_t>(p); break;
    default: v = load<int64_t>(p);
  }
  return std::to_chars(buf, end, v).ptr;
}

}  // namespace

std::vector<uint8_t> format_pcd(const PcdCloud& c, PcdEncoding encoding, const std::string& name) {
  check_fields(name, c.fields);
  if (c.data.size() != c.points() * c.point_bytes())
    throw Error(name, "cloud data has " + std::to_string(c.data.size()) + " bytes, expected " +
                          std::to_string(c.points() * c.point_bytes()));
  for (double v : c.viewpoint)
    if (!std::isfinite(v)) throw Error(name, "VIEWPOINT is not finite");
  std::string hdr;
  for (const std::string& s : c.comments) hdr += s + "\n";
  hdr += "VERSION " + c.version + "\nFIELDS";
  for (const PcdField& f : c.fields) hdr.append(" ").append(f.name);
  hdr += "\nSIZE";
  for (const PcdField& f : c.fields) hdr.append(" ").append(std::to_string(f.size));
  hdr += "\nTYPE";
  for (const PcdField& f : c.fields) hdr.append(" ").push_back(f.type);
  hdr += "\nCOUNT";
  for (const PcdField& f : c.fields) hdr.append(" ").append(std::to_string(f.count));
  hdr += "\nWIDTH " + std::to_string(c.width) + "\nHEIGHT " + std::to_string(c.height) + "\n";
  const bool identity = c.viewpoint == std::array<double, 7>{0, 0, 0, 1, 0, 0, 0};
  if (c.viewpoint_in_header || !identity) {
    hdr += "VIEWPOINT";
    for (double v : c.viewpoint) hdr.append(" ").append(io::format_double(v));
    hdr += "\n";
  }
  hdr += "POINTS " + std::to_string(c.points()) + "\nDATA " + pcd_encoding_name(encoding) + "\n";
  std::vector<uint8_t> out(hdr.begin(), hdr.end());

  if (encoding == PcdEncoding::binary) {
    out.insert(out.end(), c.data.begin(), c.data.end());
  } else if (encoding == PcdEncoding::binary_compressed) {
    if (c.data.size() > UINT32_MAX) throw Error(name, "too large for binary_compressed (> 4 GiB)");
    std::vector<uint8_t> soa(c.data.size());
    transpose(c, c.data.data(), soa.data(), true);
    // Incompressible data grows by at most one byte per 32 literals.
    std::vector<uint8_t> comp(soa.size() + soa.size() / 16 + 64);
    const unsigned csize =
        soa.empty() ? 0 : lzf_compress(soa.data(), static_cast<unsigned>(soa.size()), comp.data(),
                                       static_cast<unsigned>(comp.size()));
    if (!soa.empty() && csize == 0) throw Error(name, "LZF compression failed");
    const uint32_t sizes[2] = {csize, static_cast<uint32_t>(soa.size())};
    const uint8_t* sp = reinterpret_cast<const uint8_t*>(sizes);
    out.insert(out.end(), sp, sp + 8);
    out.insert(out.end(), comp.begin(), comp.begin() + csize);
  } else {
    const size_t rec = c.point_bytes();
    std::vector<char> line;
    for (size_t i = 0; i < c.points(); ++i) {
      line.clear();
      const uint8_t* p = c.data.data() + i * rec;
      for (const PcdField& f : c.fields)
        for (int e = 0; e < f.count; ++e, p += f.size) {
          const size_t at = line.size();
          line.resize(at + 33);
          char* start = line.data() + at;
          if (at > 0) *start++ = ' ';
          line.resize(static_cast<size_t>(format_value(f, p, start) - line.data()));
        }
      line.push_back('\n');
      out.insert(out.end(), line.begin(), line.end());
    }
  }
  return out;
}

void write_pcd(const std::string& path, const PcdCloud& cloud, PcdEncoding encoding) {
  const std::vector<uint8_t> bytes = format_pcd(cloud, encoding, path);
  write_file_atomic(path, [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace dualmap
