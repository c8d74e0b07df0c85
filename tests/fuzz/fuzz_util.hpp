#pragma once
// Shared by the libFuzzer targets: a parser may accept its input or throw dualmap::Error naming
// the input; anything else (another exception, a crash, a sanitizer report) is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "host/core/error.hpp"

namespace dualmap::fuzz {

/// The name every target passes as the file name; a rejection must name it.
inline const std::string kName = "fuzz.input";

/// Aborts (a libFuzzer finding) with `what` when `ok` is false.
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
    std::abort();
  }
}

/// Runs `f`; a dualmap::Error must name kName (or `subject`), any other exception escapes
/// to libFuzzer (reported as a crash: "uncaught exception").
template <class F>
bool accepts(F&& f, const std::string& subject = kName) {
  try {
    f();
    return true;
  } catch (const Error& e) {
    require(e.subject() == subject, "dualmap::Error names another subject");
    return false;
  }
}

inline std::vector<uint8_t> to_bytes(const uint8_t* data, size_t size) {
  return std::vector<uint8_t>(data, data + size);
}

}  // namespace dualmap::fuzz
