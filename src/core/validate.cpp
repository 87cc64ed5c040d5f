// Input validation shared by every path (§5): clear errors instead of NaN later.
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>

#include <algorithm>
#include <string>

namespace pointjet {

namespace {
bool finite(const Vec3& p) { return p.allFinite(); }
}  // namespace

void validate_points(const PointsView& points, int k) {
  if (points.empty()) throw InputError("the point cloud is empty");
  if (k < 3) throw InputError("k = " + std::to_string(k) + " is too small: k >= 3 is needed");
  if (points.size() < std::size_t(k))
    throw InputError("the cloud has " + std::to_string(points.size()) +
                     " points, fewer than k = " + std::to_string(k));
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!finite(points[i]))
      throw InputError("point " + std::to_string(i) + " has a NaN or infinite coordinate");
}

void validate_points(const Points& points, int k) { validate_points(PointsView(points), k); }

std::size_t drop_non_finite(Points& points) {
  const std::size_t before = points.size();
  points.erase(
      std::remove_if(points.begin(), points.end(), [](const Vec3& p) { return !finite(p); }),
      points.end());
  return before - points.size();
}

}  // namespace pointjet
