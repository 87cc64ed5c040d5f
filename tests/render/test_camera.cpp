// The fixed views put the world's axes where docs/cli.md says: seen from the front (+z)
// +x is right and +y up; from the back +x is left; from the top (+y) +z is down; from
// the right (+x) -z is right; iso looks along -(1, 1, 1).
#include "render/camera.hpp"

#include <pointjet/render.hpp>

#include <gtest/gtest.h>

namespace {

using pointjet::Vec3;
using pointjet::View;

// Where a point lands relative to the centre of the picture, for a cloud spanning the cube.
Eigen::Vector2d screen(View view, const Vec3& p, double* depth = nullptr) {
  pointjet::Points cube;
  for (int i = 0; i < 8; ++i)
    cube.push_back(Vec3((i & 1) * 2 - 1, (i >> 1 & 1) * 2 - 1, (i >> 2 & 1) * 2 - 1));
  pointjet::RenderParams params;
  params.view = view;
  const pointjet::detail::Camera camera(cube, params, 0.0, 200, 100);
  const auto q = camera.project(p);
  if (depth) *depth = q.depth;
  return {q.x - 100, q.y - 50};
}

TEST(RenderCamera, FixedViewsPutTheAxesWhereDocumented) {
  EXPECT_GT(screen(View::Front, Vec3(1, 0, 0)).x(), 10);
  EXPECT_LT(screen(View::Front, Vec3(0, 1, 0)).y(), -10);  // up is toward row 0
  EXPECT_LT(screen(View::Back, Vec3(1, 0, 0)).x(), -10);
  EXPECT_GT(screen(View::Top, Vec3(0, 0, 1)).y(), 10);
  EXPECT_GT(screen(View::Top, Vec3(1, 0, 0)).x(), 10);
  EXPECT_LT(screen(View::Bottom, Vec3(0, 0, 1)).y(), -10);
  EXPECT_GT(screen(View::Right, Vec3(0, 0, -1)).x(), 10);
  EXPECT_GT(screen(View::Left, Vec3(0, 0, 1)).x(), 10);
  // Nearer the eye is smaller depth.
  double near_depth = 0, far_depth = 0;
  screen(View::Front, Vec3(0, 0, 1), &near_depth);
  screen(View::Front, Vec3(0, 0, -1), &far_depth);
  EXPECT_LT(near_depth, far_depth);
  screen(View::Iso, Vec3(1, 1, 1), &near_depth);
  screen(View::Iso, Vec3(-1, -1, -1), &far_depth);
  EXPECT_LT(near_depth, far_depth);
  // Iso: the centre of the cube and the corner toward the eye coincide on the picture.
  const Eigen::Vector2d corner = screen(View::Iso, Vec3(1, 1, 1));
  EXPECT_NEAR(corner.norm(), screen(View::Iso, Vec3(0, 0, 0)).norm(), 1e-9);
}

}  // namespace
