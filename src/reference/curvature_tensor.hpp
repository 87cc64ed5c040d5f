// Internal: curvature-tensor geometry shared by the reference filters (SPEC 2, 4, 5).
#pragma once
#include <pointjet/jets.hpp>

namespace pointjet::detail {

// The rotation of least angle that takes unit vector `from` to unit vector `to`.
Mat3 minimal_rotation(const Vec3& from, const Vec3& to);

// SPEC 5 step 5 for one jet: the frame rotated minimally onto `normal`, Gamma
// re-projected onto it (SPEC 2); origin, offset, quality and flag kept.
Jet reorient_jet(const Jet& jet, const Vec3& normal);

// Smallest-|t| real root of A t^2 + B t + C = 0, numerically stable (SPEC 4); false when
// there is none.
bool smallest_quadratic_root(double A, double B, double C, double* t);

}  // namespace pointjet::detail
