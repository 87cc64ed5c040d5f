// Internal: small helpers shared by the analytic shapes.
#pragma once
#include <pointjet/errors.hpp>
#include <pointjet/types.hpp>

#include <cmath>
#include <string>

namespace pointjet::detail {

inline void require_positive(const char* shape, const char* what, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw InputError(std::string(shape) + ": " + what + " must be positive and finite, got " +
                     std::to_string(value));
}

// A unit vector along v, or `fallback` where v has no direction.
inline Vec3 direction_or(const Vec3& v, const Vec3& fallback) {
  const double n = v.norm();
  return n > 0.0 ? Vec3(v / n) : fallback;
}

}  // namespace pointjet::detail
