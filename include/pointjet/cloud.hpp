// A point cloud: positions plus optional per-point attributes.
#pragma once
#include <pointjet/las.hpp>
#include <pointjet/types.hpp>

#include <optional>
#include <string>
#include <vector>

namespace pointjet {

// A per-point property read from a file that pointjet does not interpret; it is written
// back unchanged. `type` is the PLY scalar type name ("float", "uchar", "int", ...);
// values are held as double, which represents every PLY scalar exactly.
struct ExtraProperty {
  std::string name;
  std::string type;
  std::vector<double> values;
};

// Structure of arrays. `positions` is always set; every other array is either empty
// (absent) or has one entry per point.
struct Cloud {
  Points positions;
  Points normals;               // unit normals (nx ny nz)
  std::vector<double> k1, k2;   // principal curvatures, k1 >= k2
  Points d1;                    // principal direction of k1
  std::vector<double> quality;  // jet quality in [0, 1]
  std::vector<ExtraProperty> extras;
  // The header of the LAS file the cloud was read from; none for other sources.
  std::optional<LasHeader> las;

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_curvatures() const { return !k1.empty(); }
};

// Caller-owned positions, read in place (never copied by the library): n rows of x, y, z
// as float64 or float32, row i starting at element i * stride. The memory must outlive
// the call that reads it. A Points converts implicitly.
class PointsView {
 public:
  PointsView() = default;
  PointsView(const double* xyz, std::size_t n, std::size_t stride = 3)
      : f64_(xyz), n_(n), stride_(stride) {}
  PointsView(const float* xyz, std::size_t n, std::size_t stride = 3)
      : f32_(xyz), n_(n), stride_(stride) {}
  PointsView(const Points& points)  // NOLINT(google-explicit-constructor): a view of it
      : f64_(points.empty() ? nullptr : points[0].data()), n_(points.size()) {}

  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  const void* data() const { return f64_ ? static_cast<const void*>(f64_) : f32_; }
  Vec3 operator[](std::size_t i) const {
    const std::size_t o = i * stride_;
    if (f64_) return Vec3(f64_[o], f64_[o + 1], f64_[o + 2]);
    return Vec3(double(f32_[o]), double(f32_[o + 1]), double(f32_[o + 2]));
  }

 private:
  const double* f64_ = nullptr;
  const float* f32_ = nullptr;
  std::size_t n_ = 0, stride_ = 3;
};

// The adaptor concept (as in nanoflann): any container of any point type works, given a
// function that returns its coordinates. The library never forces its own point type.
//   auto pts = pointjet::to_points(my_vector, [](const MyPt& p) { return Vec3(p.x, p.y, p.z); });
template <class Range, class PositionOf>
Points to_points(const Range& range, PositionOf position_of) {
  Points out;
  for (const auto& p : range) out.push_back(position_of(p));
  return out;
}

// Copies n points stored as xyz triples with a stride (in elements) from caller memory.
template <class Real>
Points to_points(const Real* xyz, std::size_t n, std::size_t stride = 3) {
  Points out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] =
        Vec3(double(xyz[i * stride]), double(xyz[i * stride + 1]), double(xyz[i * stride + 2]));
  return out;
}

}  // namespace pointjet
