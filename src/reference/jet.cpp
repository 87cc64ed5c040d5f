// The jet's derived quantities (SPEC 1 orientation, SPEC 2 curvature tensor).
#include <pointjet/jets.hpp>

namespace pointjet {

Mat3 Jet::gamma() const {
  const Vec3 x = ex(), y = ey();
  return 0.5 * k1 * x * x.transpose() + 0.5 * k2 * y * y.transpose();
}

Jet Jet::aligned_to(const Vec3& n) const {
  if (normal().dot(n) >= 0) return *this;
  // Flip e_z and swap the roles of the axes: curvatures change sign, k1 >= k2 holds
  // again with k1' = -k2, and (e_y, e_x, -e_z) is still right-handed.
  Jet out = *this;
  out.frame.col(0) = ey();
  out.frame.col(1) = ex();
  out.frame.col(2) = -normal();
  out.k1 = -k2;
  out.k2 = -k1;
  out.offset = -offset;  // origin = p_i + c e_z holds with the flipped normal
  return out;
}

}  // namespace pointjet
