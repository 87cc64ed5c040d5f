// Test meshes shared by the eval tests.
#pragma once
#include <pointjet/types.hpp>

#include <cmath>

namespace pjtest {

// A closed torus mesh from a parametric nu x nv grid (curved, every face different).
inline pointjet::Mesh torus_mesh(int nu, int nv, double R = 1.0, double r = 0.4) {
  using pointjet::Index;
  const double pi = std::acos(-1.0);
  pointjet::Mesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * pi * i / nu, v = 2 * pi * j / nv;
      m.vertices.emplace_back((R + r * std::cos(v)) * std::cos(u),
                              (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  auto id = [&](int i, int j) { return Index(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

}  // namespace pjtest
