// Internal: where the eye is and how a world point lands on the picture.
#pragma once
#include <pointjet/render.hpp>

namespace pointjet::detail {

struct Projected {
  double x = 0, y = 0;         // pixel coordinates (x right, y down; pixel centres at +0.5)
  double depth = 0;            // along the viewing direction; smaller is nearer
  double pixels_per_unit = 0;  // the local scale of the picture at this point
  bool visible = false;        // in front of the eye (perspective)
};

class Camera {
 public:
  // Frames `points` (with discs of `radius`) in a plot of width x height pixels.
  // Throws InputError when the eye equals `at` or `up` is parallel to the view.
  Camera(const Points& points, const RenderParams& params, double radius, int width, int height);

  Projected project(const Vec3& p) const;
  // Camera coordinates (right, up, forward) of p, from the eye (perspective) or the
  // frame's centre (orthographic): depth is the third.
  Vec3 to_camera(const Vec3& p) const { return axes_ * (p - origin_); }
  // The ray through the picture point (x, y) in camera coordinates: origin + t direction,
  // with direction.z() = 1 (so t is the depth of the point it reaches).
  void ray(double x, double y, Vec3& origin, Vec3& direction) const;
  // The farthest a disc of `radius` at p reaches on the picture from p's projection.
  double reach(const Projected& p, double radius) const;
  // Unit vector from p toward the eye (the headlight's direction at p).
  Vec3 toward_eye(const Vec3& p) const;
  // World -> camera axes: rows are right, up and forward.
  const Mat3& axes() const { return axes_; }
  double pixels_per_unit() const { return pixels_per_unit_; }

 private:
  bool perspective_ = false;
  Mat3 axes_ = Mat3::Identity();
  Vec3 origin_ = Vec3::Zero();  // the eye (perspective) or the frame's centre (orthographic)
  double pixels_per_unit_ = 1;  // orthographic scale, or the perspective scale at `at`
  double focal_ = 1;            // perspective: pixels per unit at unit depth
  double cx_ = 0, cy_ = 0;      // the pixel where the view axis lands
};

}  // namespace pointjet::detail
