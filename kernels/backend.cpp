#include "kernels/backend.hpp"

#include <omp.h>

#include <algorithm>
#include <memory>
#include <thread>
#include <vector>

#include "host/core/error.hpp"

namespace dualmap {

Backend parse_backend(const std::string& name) {
  if (name == "serial") return Backend::Serial;
  if (name == "tbb") return Backend::Tbb;
  if (name == "openmp" || name == "omp") return Backend::OpenMP;
  if (name == "vulkan") return Backend::Vulkan;
  throw Error("--backend", "unknown back-end '" + name + "' (serial, tbb, openmp, vulkan)");
}

const char* backend_name(Backend b) {
  switch (b) {
    case Backend::Serial: return "serial";
    case Backend::Tbb: return "tbb";
    case Backend::OpenMP: return "openmp";
    case Backend::Vulkan: return "vulkan";
  }
  return "?";
}

int thread_count(const Exec& exec) {
  if (exec.backend == Backend::Serial) return 1;
  if (exec.threads > 0) return exec.threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

namespace detail {
void openmp_for(size_t n, int threads, void (*body)(void*, size_t, size_t), void* ctx) {
  const long long chunk = 1024;
  const long long chunks = static_cast<long long>((n + chunk - 1) / chunk);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (long long k = 0; k < chunks; ++k) {
    const size_t b = static_cast<size_t>(k * chunk);
    const size_t e = std::min(n, b + static_cast<size_t>(chunk));
    body(ctx, b, e);
  }
}

tbb::task_arena& tbb_arena(int threads) {
  static thread_local std::vector<std::unique_ptr<tbb::task_arena>> arenas;
  const size_t k = static_cast<size_t>(std::max(threads, 1));
  if (arenas.size() <= k) arenas.resize(k + 1);
  if (!arenas[k]) arenas[k] = std::make_unique<tbb::task_arena>(static_cast<int>(k));
  return *arenas[k];
}
}  // namespace detail

}  // namespace dualmap
