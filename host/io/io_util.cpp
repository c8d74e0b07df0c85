#include "host/io/io_util.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "host/core/error.hpp"

namespace dualmap::io {

std::vector<uint8_t> read_file_bytes(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, std::string("cannot open for reading: ") + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw Error(path, "cannot determine the file size");
  in.seekg(0, std::ios::beg);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw Error(path, "read failed");
  return bytes;
}

namespace {

template <typename T>
std::string format_floating(T v) {
  if (std::isnan(v)) return std::signbit(v) ? "-nan" : "nan";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, res.ptr);
}

std::string_view strip_plus(std::string_view t) {
  if (t.size() > 1 && t[0] == '+' && t[1] != '-') t.remove_prefix(1);
  return t;
}

template <typename T>
bool parse_floating(std::string_view token, T& out) {
  token = strip_plus(token);
  if (token.empty()) return false;
  auto res = std::from_chars(token.data(), token.data() + token.size(), out);
  // Out of range (e.g. 1e999) is rejected rather than silently clamped.
  return res.ec == std::errc() && res.ptr == token.data() + token.size();
}

template <typename T>
bool parse_integer(std::string_view token, T& out) {
  token = strip_plus(token);
  if (token.empty()) return false;
  auto res = std::from_chars(token.data(), token.data() + token.size(), out);
  return res.ec == std::errc() && res.ptr == token.data() + token.size();
}

}  // namespace

std::string format_float(float v) { return format_floating(v); }
std::string format_double(double v) { return format_floating(v); }
bool parse_number(std::string_view t, double& out) { return parse_floating(t, out); }
bool parse_number(std::string_view t, float& out) { return parse_floating(t, out); }
bool parse_number(std::string_view t, int64_t& out) { return parse_integer(t, out); }
bool parse_number(std::string_view t, uint64_t& out) { return parse_integer(t, out); }

std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    auto space = [&](size_t k) {
      return line[k] == ' ' || line[k] == '\t' || line[k] == '\r' || line[k] == '\n';
    };
    while (i < line.size() && space(i)) ++i;
    size_t j = i;
    while (j < line.size() && !space(j)) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string excerpt(std::string_view s, size_t max) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (size_t i = 0; i < s.size() && i < max; ++i) {
    const unsigned char ch = static_cast<unsigned char>(s[i]);
    if (ch >= 0x20 && ch < 0x7f) {
      out.push_back(static_cast<char>(ch));
    } else {
      out += "\\x";
      out.push_back(hex[ch >> 4]);
      out.push_back(hex[ch & 15]);
    }
  }
  if (s.size() > max) out += "...";
  return out;
}

bool checked_mul(size_t a, size_t b, size_t& out) { return !__builtin_mul_overflow(a, b, &out); }

}  // namespace dualmap::io
