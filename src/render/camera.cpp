// The fixed views, the eye/at pair, and the framing: orthographic fits the cloud's extent
// across the view; perspective backs off until the bounding sphere fits the field of view.
#include "render/camera.hpp"

#include <pointjet/errors.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace pointjet::detail {
namespace {

constexpr double kMargin = 0.04;  // of the smaller side, on every side of the cloud

struct Direction {
  Vec3 to_eye;  // from the target to the eye
  Vec3 up;
};

Direction view_direction(View view) {
  switch (view) {
    case View::Front:
      return {Vec3(0, 0, 1), Vec3(0, 1, 0)};
    case View::Back:
      return {Vec3(0, 0, -1), Vec3(0, 1, 0)};
    case View::Left:
      return {Vec3(-1, 0, 0), Vec3(0, 1, 0)};
    case View::Right:
      return {Vec3(1, 0, 0), Vec3(0, 1, 0)};
    case View::Top:
      return {Vec3(0, 1, 0), Vec3(0, 0, -1)};
    case View::Bottom:
      return {Vec3(0, -1, 0), Vec3(0, 0, 1)};
    case View::Iso:
      return {Vec3(1, 1, 1).normalized(), Vec3(0, 1, 0)};
  }
  return {Vec3(0, 0, 1), Vec3(0, 1, 0)};
}

// The span of `v` that the framing fits: its 0.1% and 99.9% percentiles, widened by 5%
// of their distance on each side but never past the extremes. A scan's few far outliers
// then fall off the picture instead of shrinking the object; a compact cloud keeps its
// full extent (the widening reaches its extremes).
std::pair<double, double> framed_span(std::vector<double> v) {
  const auto at = [&](double q) {
    const std::size_t i = std::size_t(q * double(v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(i), v.end());
    return v[i];
  };
  const double lo = at(0.001), hi = at(0.999), pad = 0.05 * (hi - lo);
  const auto [min, max] = std::minmax_element(v.begin(), v.end());
  return {std::max(*min, lo - pad), std::min(*max, hi + pad)};
}

Mat3 look_axes(const Vec3& forward, const Vec3& up) {
  const Vec3 right = forward.cross(up);
  if (!(right.norm() > 1e-9 * up.norm()))
    throw InputError("render: the up direction is parallel to the viewing direction");
  const Vec3 r = right.normalized();
  Mat3 axes;
  axes.row(0) = r.transpose();
  axes.row(1) = r.cross(forward).normalized().transpose();  // the picture's up
  axes.row(2) = forward.transpose();
  return axes;
}

}  // namespace

Camera::Camera(const Points& points, const RenderParams& params, double radius, int width,
               int height) {
  // The framed box of the cloud along the world axes: the views look at its centre.
  Eigen::AlignedBox3d box;
  std::vector<double> coordinate(points.size());
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t i = 0; i < points.size(); ++i) coordinate[i] = points[i][axis];
    const auto [lo, hi] = framed_span(coordinate);
    box.min()[axis] = lo;
    box.max()[axis] = hi;
  }
  const Vec3 centre = box.center();
  cx_ = 0.5 * width;
  cy_ = 0.5 * height;
  const double margin = kMargin * std::min(width, height);

  Vec3 target = centre, forward, up = params.up;
  if (params.eye && params.at) {
    const Vec3 d = *params.at - *params.eye;
    if (!(d.norm() > 0)) throw InputError("render: --eye and --at are the same point");
    forward = d.normalized();
    target = *params.at;
  } else {
    const Direction v = view_direction(params.view);
    forward = -v.to_eye;
    up = v.up;
  }
  axes_ = look_axes(forward, up);
  perspective_ = params.projection == Projection::Perspective;

  if (!perspective_) {
    // Fit the framed extent across the view, discs included, in the plot less its margins.
    Eigen::AlignedBox2d extent;
    for (int axis = 0; axis < 2; ++axis) {
      for (std::size_t i = 0; i < points.size(); ++i)
        coordinate[i] = axes_.row(axis).dot(points[i] - centre);
      const auto [lo, hi] = framed_span(coordinate);
      extent.min()[axis] = lo;
      extent.max()[axis] = hi;
    }
    const Eigen::Vector2d size = extent.sizes().array() + 2 * radius;
    const double sx = (width - 2 * margin) / std::max(size.x(), 1e-300);
    const double sy = (height - 2 * margin) / std::max(size.y(), 1e-300);
    pixels_per_unit_ = std::min(sx, sy);
    const Eigen::Vector2d mid = extent.center();
    origin_ = centre + axes_.row(0).transpose() * mid.x() + axes_.row(1).transpose() * mid.y();
    return;
  }

  const double half = 0.5 * params.fov_deg * M_PI / 180.0;
  focal_ = 0.5 * (std::min(width, height) - 2 * margin) / std::tan(half);
  if (params.eye && params.at) {
    origin_ = *params.eye;
  } else {
    double r = 0;
    for (const Vec3& p : points)
      if (box.contains(p)) r = std::max(r, (p - centre).norm());
    r = std::max(r + radius, 1e-300);
    origin_ = centre - forward * (r / std::sin(half));
  }
  pixels_per_unit_ = focal_ / std::max((target - origin_).norm(), 1e-300);
}

Projected Camera::project(const Vec3& p) const {
  const Vec3 c = axes_ * (p - origin_);
  Projected out;
  if (!perspective_) {
    out.x = cx_ + pixels_per_unit_ * c.x();
    out.y = cy_ - pixels_per_unit_ * c.y();
    out.depth = c.z();
    out.pixels_per_unit = pixels_per_unit_;
    out.visible = true;
    return out;
  }
  out.visible = c.z() > 0;
  if (!out.visible) return out;
  out.pixels_per_unit = focal_ / c.z();
  out.x = cx_ + out.pixels_per_unit * c.x();
  out.y = cy_ - out.pixels_per_unit * c.y();
  out.depth = c.z();
  return out;
}

void Camera::ray(double x, double y, Vec3& origin, Vec3& direction) const {
  if (!perspective_) {
    origin = Vec3((x - cx_) / pixels_per_unit_, -(y - cy_) / pixels_per_unit_, 0);
    direction = Vec3(0, 0, 1);
    return;
  }
  origin = Vec3::Zero();
  direction = Vec3((x - cx_) / focal_, -(y - cy_) / focal_, 1);
}

double Camera::reach(const Projected& p, double radius) const {
  if (!perspective_) return radius * pixels_per_unit_;
  // The disc's nearest part may be up to `radius` nearer the eye than its centre.
  const double z = p.depth - radius;
  return z > 0 ? radius * focal_ / z : INFINITY;
}

Vec3 Camera::toward_eye(const Vec3& p) const {
  if (!perspective_) return -axes_.row(2).transpose();
  const Vec3 d = origin_ - p;
  const double n = d.norm();
  return n > 0 ? Vec3(d / n) : Vec3(-axes_.row(2).transpose());
}

}  // namespace pointjet::detail
