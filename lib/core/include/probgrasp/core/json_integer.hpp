#pragma once
// Integers from JSON headers of files (volume, collision map, FC LUT, dataset.json).
// nlohmann's get<int>() casts a stored double straight to int: 1e300 there is undefined
// behaviour, and a value beyond the type's range wraps silently. Here a value must be an
// integer (or a double with an integral value) within [lo, hi], else a DataError names the
// file and field.
#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp {

template <class Int>
Int jsonInteger(const nlohmann::json& j, const std::string& source, const std::string& field,
                Int lo = std::numeric_limits<Int>::min(), Int hi = std::numeric_limits<Int>::max()) {
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(hi) || (lo > 0 && v < static_cast<std::uint64_t>(lo)))
      throwDataError(source, field, "must be " + range + ", got " + j.dump());
    return static_cast<Int>(v);
  }
  if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    if ((v < 0 && (lo >= 0 || v < static_cast<std::int64_t>(lo))) ||
        (v >= 0 && static_cast<std::uint64_t>(v) > static_cast<std::uint64_t>(hi)) ||
        (v >= 0 && lo > 0 && static_cast<std::uint64_t>(v) < static_cast<std::uint64_t>(lo)))
      throwDataError(source, field, "must be " + range + ", got " + j.dump());
    return static_cast<Int>(v);
  }
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!(v >= static_cast<double>(lo) && v <= static_cast<double>(hi)) || v != std::floor(v))
      throwDataError(source, field, "must be " + range + ", got " + j.dump());
    // The bounds as doubles may round up (2^64 - 1 -> 2^64): cast only what is inside.
    if (v >= std::ldexp(1.0, std::numeric_limits<Int>::digits)) throwDataError(source, field, "must be " + range);
    return static_cast<Int>(v);
  }
  throwDataError(source, field, "must be " + range + ", got " + j.dump());
}

}  // namespace probgrasp
