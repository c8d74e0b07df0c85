#pragma once
// Small helpers shared by the file readers and writers of host/io.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dualmap::io {

/// The whole content of `path`. Throws Error(path, ...) when it cannot be opened or read,
/// or is a folder.
std::vector<uint8_t> read_file_bytes(const std::string& path);

/// Shortest decimal text that parses back to exactly `v` ("nan", "-nan", "inf", "-inf" for
/// the non-finite values).
std::string format_float(float v);
std::string format_double(double v);

/// Parses a whole token as a number (a leading '+' allowed; "nan"/"inf" accepted for
/// floating types). Returns false when the token is not entirely a valid number in range.
bool parse_number(std::string_view token, double& out);
bool parse_number(std::string_view token, float& out);
bool parse_number(std::string_view token, int64_t& out);
bool parse_number(std::string_view token, uint64_t& out);

/// Splits `line` at spaces, tabs, carriage returns and newlines, dropping empty pieces.
std::vector<std::string_view> split_tokens(std::string_view line);

/// `s` made safe to quote in an error message: bytes outside printable ASCII become \xNN and
/// text beyond `max` characters is cut and marked "...".
std::string excerpt(std::string_view s, size_t max = 40);

/// `a * b`, or false on overflow of size_t.
bool checked_mul(size_t a, size_t b, size_t& out);

}  // namespace dualmap::io
