// The Vulkan RAII layer (host/vk/) and the dispatch helper (kernels/vulkan/dispatch.hpp),
// exercised with the layer's own test kernel shaders/vk_saxpy.comp. Runs on lavapipe here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <vector>

#include "host/core/error.hpp"
#include "host/vk/available.hpp"

#if DUALMAP_HAVE_VULKAN
#include "host/vk/context.hpp"
#include "kernels/vulkan/dispatch.hpp"
#include "shaders/shared.h"

namespace dualmap {
namespace {

#define SKIP_WITHOUT_VULKAN() \
  if (!vulkan_available()) GTEST_SKIP() << vulkan_unavailable_reason()

constexpr const char* kLavapipeIcd = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json";

/// y = a*x + y on the device; returns the timing.
vulkan::DispatchTiming saxpy(float a, const std::vector<float>& x, std::vector<float>& y) {
  const gpu::VkSaxpyPush push{static_cast<uint32_t>(x.size()), a};
  const vulkan::Binding b[] = {vulkan::input(x), vulkan::in_out(y)};
  return vulkan::dispatch("vk_saxpy", b, &push, sizeof push, x.size());
}

/// The C++ twin of vk_saxpy.comp (built with -ffp-contract=off, like `precise`).
std::vector<float> saxpy_reference(float a, const std::vector<float>& x, std::vector<float> y) {
  for (size_t i = 0; i < x.size(); ++i) y[i] = a * x[i] + y[i];
  return y;
}

std::vector<float> random_floats(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1e3f, 1e3f);
  std::vector<float> v(n);
  for (float& f : v) f = u(rng);
  return v;
}

TEST(VkLayer, FindsLavapipeWhenItIsTheOnlyDriver) {
  const char* icd = std::getenv("VK_DRIVER_FILES");
  if (!icd || std::string(icd) != kLavapipeIcd || !std::filesystem::exists(kLavapipeIcd))
    GTEST_SKIP() << "VK_DRIVER_FILES is not " << kLavapipeIcd << " (ctest sets it)";
  ASSERT_TRUE(vulkan_available()) << vulkan_unavailable_reason();
  const vk::Device& d = vk::context().device;
  EXPECT_NE(d.name().find("llvmpipe"), std::string::npos) << d.name();
  EXPECT_STREQ(d.type_name(), "CPU");
  EXPECT_NE(vulkan_status().find("llvmpipe"), std::string::npos);
  EXPECT_TRUE(d.has_timestamps());
}

TEST(VkLayer, NoDeviceGivesTheDocumentedError) {
  // Runs in a fresh process (threadsafe death test) where the driver list names no driver.
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        setenv("VK_DRIVER_FILES", "/nonexistent/no_icd.json", 1);
        setenv("VK_ICD_FILENAMES", "/nonexistent/no_icd.json", 1);
        const std::string reason = vulkan_unavailable_reason();
        bool threw = false;
        try {
          vk::context();
        } catch (const Error& e) {
          threw = e.subject() == "vulkan" && e.what() == reason;
        }
        std::fprintf(stderr, "%s\n", reason.c_str());
        std::exit(threw && !vulkan_available() ? 0 : 1);
      },
      ::testing::ExitedWithCode(0),
      "vulkan: no Vulkan device found \\(install mesa-vulkan-drivers for lavapipe\\)");
}

TEST(VkLayer, SaxpyMatchesTheCppTwinBitForBit) {
  SKIP_WITHOUT_VULKAN();
  // Sizes around the workgroup size, and one that is not a multiple of anything.
  for (size_t n : {size_t{1}, size_t{63}, size_t{64}, size_t{65}, size_t{100003}}) {
    const std::vector<float> x = random_floats(n, 1);
    std::vector<float> y = random_floats(n, 2);
    const std::vector<float> want = saxpy_reference(0.37f, x, y);
    saxpy(0.37f, x, y);
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(y[i], want[i]) << "n=" << n << " i=" << i;
  }
}

TEST(VkLayer, PassesOfOneSubmissionSeeEachOthersWrites) {
  SKIP_WITHOUT_VULKAN();
  const std::vector<float> x = random_floats(1000, 7);
  std::vector<float> y = random_floats(1000, 8);
  const std::vector<float> want = saxpy_reference(-2.5f, x, saxpy_reference(0.5f, x, y));
  const gpu::VkSaxpyPush first{1000, 0.5f}, second{1000, -2.5f};
  const vulkan::Pass passes[] = {{"vk_saxpy", &first, sizeof first, x.size()},
                                 {"vk_empty", nullptr, 0, 1},  // fewer bindings than given
                                 {"vk_saxpy", &second, sizeof second, x.size()}};
  const vulkan::Binding b[] = {vulkan::input(x), vulkan::in_out(y)};
  vulkan::dispatch_passes(passes, b);
  EXPECT_EQ(y, want);
}

TEST(VkLayer, PipelinesAreSpecialisedPerVariant) {
  SKIP_WITHOUT_VULKAN();
  // vk_variant.comp writes its specialisation constant: each variant gets a pipeline of its
  // own (built once, then reused), alone and as passes of one submission.
  const size_t n = 300;
  const gpu::VkSaxpyPush push{static_cast<uint32_t>(n), 0.0f};
  std::vector<float> y(n, -1.0f);
  const vulkan::Binding b[] = {vulkan::in_out(y)};
  for (uint32_t variant : {0u, 3u, 7u, 3u, 0u}) {
    vulkan::dispatch("vk_variant", b, &push, sizeof push, n, variant);
    ASSERT_EQ(y, std::vector<float>(n, static_cast<float>(variant))) << "variant " << variant;
  }
  vk::Context& ctx = vk::context();
  EXPECT_EQ(&ctx.pipeline("vk_variant", 1, sizeof push, 3),
            &ctx.pipeline("vk_variant", 1, sizeof push, 3));
  EXPECT_NE(&ctx.pipeline("vk_variant", 1, sizeof push, 3),
            &ctx.pipeline("vk_variant", 1, sizeof push, 7));
  EXPECT_EQ(ctx.pipeline("vk_variant", 1, sizeof push, 7).variant(), 7u);
  const gpu::VkSaxpyPush half{static_cast<uint32_t>(n / 2), 0.0f};
  const vulkan::Pass passes[] = {{"vk_variant", &push, sizeof push, n, 5},
                                 {"vk_variant", &half, sizeof half, n / 2, 9}};
  vulkan::dispatch_passes(passes, b);
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(y[i], i < n / 2 ? 9.0f : 5.0f) << "i=" << i;
}

TEST(VkLayer, AcosMatchesTheCppLibrary) {
  SKIP_WITHOUT_VULKAN();
  // Every 10^-5 of [-1, 1] plus the end points: within 1 ulp of std::acos (measured max 1 ulp;
  // lavapipe's built-in acos is off by up to 3900 ulp = 1.6e-4 rad).
  const size_t n = 200001;
  std::vector<float> x(n), y(n);
  for (size_t i = 0; i < n; ++i) x[i] = -1.0f + 2.0f * static_cast<float>(i) / (n - 1);
  x.back() = 1.0f;
  const gpu::VkSaxpyPush push{static_cast<uint32_t>(n), 0.0f};
  const vulkan::Binding b[] = {vulkan::input(x), vulkan::in_out(y)};
  vulkan::dispatch("vk_acos", b, &push, sizeof push, n);
  int max_ulp = 0;
  for (size_t i = 0; i < n; ++i) {
    const float want = std::acos(x[i]);
    int32_t a, g;
    std::memcpy(&a, &want, 4);
    std::memcpy(&g, &y[i], 4);
    max_ulp = std::max(max_ulp, std::abs(a - g));
  }
  EXPECT_LE(max_ulp, 1);
}

TEST(VkLayer, LargeDispatchUsesATwoDimensionalGrid) {
  SKIP_WITHOUT_VULKAN();
  const uint32_t max_x = vk::context().device.properties().limits.maxComputeWorkGroupCount[0];
  const size_t n = size_t{max_x} * DUALMAP_WORKGROUP_SIZE + 1000;  // spills into y
  if (n > (size_t{64} << 20)) GTEST_SKIP() << "device grid too large to fill in a unit test";
  std::vector<float> x(n), y(n, 1.0f);
  for (size_t i = 0; i < n; ++i) x[i] = static_cast<float>(i % 1000);
  saxpy(2.0f, x, y);
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(y[i], 2.0f * x[i] + 1.0f) << "i=" << i;
}

TEST(VkLayer, BuffersRoundTripAndAreReusedWhenBigEnough) {
  SKIP_WITHOUT_VULKAN();
  std::vector<float> x = random_floats(5000, 3), y = random_floats(5000, 4);
  const std::vector<float> y0 = y;
  saxpy(0.0f, x, y);  // 0*x + y == y exactly: y went to the device and back unchanged
  EXPECT_EQ(y, y0);
  vk::Context& ctx = vk::context();
  const size_t held = ctx.buffer_bytes();
  const void* slot0 = ctx.slot(0, 16).data();
  std::vector<float> xs(100, 1.0f), ys(100, 2.0f);
  saxpy(3.0f, xs, ys);  // smaller: the same buffers serve
  EXPECT_EQ(ctx.buffer_bytes(), held);
  EXPECT_EQ(ctx.slot(0, 16).data(), slot0);
  EXPECT_EQ(ys, std::vector<float>(100, 5.0f));
}

TEST(VkLayer, PipelinesAreBuiltOnceAndChecked) {
  SKIP_WITHOUT_VULKAN();
  vk::Context& ctx = vk::context();
  vk::ComputePipeline& a = ctx.pipeline("vk_saxpy", 2, sizeof(gpu::VkSaxpyPush));
  vk::ComputePipeline& b = ctx.pipeline("vk_saxpy", 2, sizeof(gpu::VkSaxpyPush));
  EXPECT_EQ(&a, &b);
  EXPECT_NE(&ctx.pipeline("vk_saxpy", 3, sizeof(gpu::VkSaxpyPush)), &a);  // a superset layout
  EXPECT_THROW(ctx.pipeline("vk_saxpy", 1, sizeof(gpu::VkSaxpyPush)), Error);
  try {
    ctx.pipeline("no_such_shader", 1, 0);
    FAIL() << "unknown shader accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "vulkan");
    EXPECT_NE(std::string(e.what()).find("no_such_shader"), std::string::npos);
  }
}

TEST(VkLayer, TimestampsMeasureTheKernelOnly) {
  SKIP_WITHOUT_VULKAN();
  if (!vk::context().device.has_timestamps()) GTEST_SKIP() << "queue has no timestamps";
  const std::vector<float> x = random_floats(1 << 20, 5);
  std::vector<float> y = random_floats(1 << 20, 6);
  const vulkan::KernelClock before = vulkan::kernel_clock();
  const vulkan::DispatchTiming t = saxpy(1.5f, x, y);
  const vulkan::KernelClock after = vulkan::kernel_clock();
  EXPECT_GT(t.kernel_ms, 0.0);
  EXPECT_LE(t.kernel_ms, t.total_ms);  // the host time includes the 8 MB of copies
  EXPECT_EQ(after.dispatches, before.dispatches + 1);
  EXPECT_NEAR(after.kernel_ms - before.kernel_ms, t.kernel_ms, 1e-9);
}

TEST(VkLayer, EmptyDispatchAndZeroItems) {
  SKIP_WITHOUT_VULKAN();
  const vulkan::DispatchTiming t = vulkan::dispatch("vk_empty", {}, nullptr, 0, 1);
  EXPECT_GE(t.total_ms, 0.0);
  std::vector<float> x, y;
  const vulkan::DispatchTiming none = saxpy(1.0f, x, y);  // nothing to do
  EXPECT_EQ(none.total_ms, 0.0);
}

TEST(VkLayer, WrongBufferCountIsAnError) {
  SKIP_WITHOUT_VULKAN();
  std::vector<float> x(10);
  const gpu::VkSaxpyPush push{10, 1.0f};
  const vulkan::Binding b[] = {vulkan::input(x)};
  EXPECT_THROW(vulkan::dispatch("vk_saxpy", b, &push, sizeof push, x.size()), Error);
}

}  // namespace
}  // namespace dualmap
#else
TEST(VkLayer, BuiltWithoutVulkan) {
  EXPECT_FALSE(dualmap::vulkan_available());
  GTEST_SKIP() << dualmap::vulkan_unavailable_reason();
}
#endif
