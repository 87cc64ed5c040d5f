// Host side of kernels/filters.cl: the curvature, normal and point filters and the jet
// update (SPEC 3-6, R5-R7), each a gather kernel over the neighbour table.
#include "opencl/kernel_call.hpp"
#include "opencl/opencl_backend.hpp"

#include <pointjet/errors.hpp>

namespace pointjet::detail {

StageReport OpenCLBackend::filter_curvature(const FilterParams&, const PassScales&) {
  require_jets("filter_curvature");
  throw OpenCLError("filter_curvature", CL_INVALID_OPERATION, "not implemented yet");
}

StageReport OpenCLBackend::filter_normals(const FilterParams&, const PassScales&, NormalFilter) {
  require_jets("filter_normals");
  throw OpenCLError("filter_normals", CL_INVALID_OPERATION, "not implemented yet");
}

void OpenCLBackend::update_jets() {
  require_jets("update_jets");
  throw OpenCLError("update_jets", CL_INVALID_OPERATION, "not implemented yet");
}

StageReport OpenCLBackend::filter_points(const FilterParams&, const PassScales&, PointFilter) {
  require_jets("filter_points");
  throw OpenCLError("filter_points", CL_INVALID_OPERATION, "not implemented yet");
}

}  // namespace pointjet::detail
