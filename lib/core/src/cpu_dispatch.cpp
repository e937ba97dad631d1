#include "probgrasp/core/cpu_dispatch.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>

#include <spdlog/spdlog.h>

namespace probgrasp {
namespace {

SimdLevel detect() {
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) return SimdLevel::Avx2;  // CPU and OS (XSAVE) support
  return SimdLevel::Sse2;                                      // the x86-64 baseline
#elif defined(__SSE2__)
  return SimdLevel::Sse2;
#else
  return SimdLevel::Scalar;
#endif
}

SimdLevel capped(SimdLevel cpu) {
  const char* env = std::getenv("PROBGRASP_SIMD");
  if (!env || !*env) return cpu;
  SimdLevel want;
  if (std::strcmp(env, "scalar") == 0)
    want = SimdLevel::Scalar;
  else if (std::strcmp(env, "sse2") == 0)
    want = SimdLevel::Sse2;
  else if (std::strcmp(env, "avx2") == 0)
    want = SimdLevel::Avx2;
  else {
    spdlog::warn("PROBGRASP_SIMD={}: not one of scalar, sse2, avx2; ignored", env);
    return cpu;
  }
  return static_cast<int>(want) < static_cast<int>(cpu) ? want : cpu;
}

}  // namespace

SimdLevel cpuSimdLevel() {
  static const SimdLevel level = detect();
  return level;
}

namespace {
std::atomic<int>& cap() {
  static std::atomic<int> c{static_cast<int>(capped(cpuSimdLevel()))};
  return c;
}
}  // namespace

SimdLevel simdLevel() { return static_cast<SimdLevel>(cap().load(std::memory_order_relaxed)); }

void setSimdLevelCap(SimdLevel level) {
  const int c = static_cast<int>(level) < static_cast<int>(cpuSimdLevel()) ? static_cast<int>(level)
                                                                           : static_cast<int>(cpuSimdLevel());
  cap().store(c, std::memory_order_relaxed);
}

std::string simdLevelName(SimdLevel level) {
  switch (level) {
    case SimdLevel::Scalar:
      return "scalar";
    case SimdLevel::Sse2:
      return "sse2";
    case SimdLevel::Avx2:
      return "avx2";
  }
  return "?";
}

}  // namespace probgrasp
