// Plain geometric types used across the library: Eigen in, Eigen out.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace pointjet {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index = std::int32_t;  // point indices, as stored in the neighbour table
using Points = std::vector<Vec3>;

// A triangle mesh: used as a reference surface (evaluation) and as a sampling source.
struct Mesh {
  Points vertices;
  std::vector<std::array<Index, 3>> faces;
};

}  // namespace pointjet
