#pragma once
// What `for (m times) x += 1.0;` leaves in x, bit for bit, in O(number of binades) steps
// (x >= 0, x + m < 2^53). Sums that must match a sequential reference exactly (the pose
// resolution's eq 109 sum, where most gripper points read exactly 1 in free space) can add
// a run of ones at once: within one binade [2^e, 2^(e+1)) x is a multiple of its ulp <= 1,
// so every x + k below 2^(e+1) is representable and the k single steps are exact; only the
// step that crosses into the next binade may round, and it is taken as a real addition.
#include <cmath>
#include <cstddef>

namespace probgrasp {

inline double addOnesSequentially(double x, size_t m) {
  while (m > 0) {
    if (!(x >= 1.0)) {  // [0, 1): ulp(x) < 1, the single step may round
      x += 1.0;
      --m;
      continue;
    }
    const double next = std::ldexp(1.0, std::ilogb(x) + 1);  // the next power of two, > x
    const double room = next - x;                            // exact (Sterbenz)
    const double exact_steps = std::ceil(room) - 1.0;        // k >= 1 with x + k < next
    if (exact_steps >= 1.0) {
      const double k = std::min(exact_steps, static_cast<double>(m));
      x += k;  // x + k is representable: exact
      m -= static_cast<size_t>(k);
      if (m == 0) break;
    }
    x += 1.0;  // the crossing step, rounded as the sequential loop rounds it
    --m;
  }
  return x;
}

}  // namespace probgrasp
