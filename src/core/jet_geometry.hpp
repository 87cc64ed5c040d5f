// Internal: curvature-tensor geometry of the filters (docs/method.md §6, §8, §10).
#pragma once
#include <pointjet/jet.hpp>

#include <optional>

namespace pointjet::detail {

// The rotation of least angle that takes unit vector `from` to unit vector `to`.
Mat3 minimal_rotation(const Vec3& from, const Vec3& to);

// The jet update of §10 for one jet: the frame rotated minimally onto `normal`, Gamma
// re-projected onto it (§6); origin, offset, quality and flag kept.
Jet reorient_jet(const Jet& jet, const Vec3& normal);

// Smallest-|t| real root of A t^2 + B t + C = 0, numerically stable (§8); none when
// there is no finite real root.
std::optional<double> smallest_quadratic_root(double A, double B, double C);

}  // namespace pointjet::detail
