#pragma once
// CPU time [s] of the calling thread or of the whole process (POSIX clock_gettime). Budgets
// and per-stage figures use it where wall time would measure the machine's load instead of
// the work (the IK budget, tracking's per-frame cost, the simulation's real-time factor).
#include <ctime>

namespace probgrasp {

inline double cpuSeconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// CPU time of the calling thread [s].
inline double threadCpuSeconds() { return cpuSeconds(CLOCK_THREAD_CPUTIME_ID); }

/// CPU time of the process, all threads [s].
inline double processCpuSeconds() { return cpuSeconds(CLOCK_PROCESS_CPUTIME_ID); }

}  // namespace probgrasp
