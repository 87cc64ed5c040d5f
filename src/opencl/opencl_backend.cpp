// OpenCLBackend: device state, the table (resident or streamed), reading results back.
// The stages themselves are in jets_stage.cpp and filter_stages.cpp.
#include "opencl/opencl_backend.hpp"

#include "opencl/kernel_call.hpp"

#include <pointjet/errors.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace pointjet::detail {
namespace {

// Rows per enqueue when the table is resident: small enough for prompt progress and
// cancellation, large enough that draining the queue costs nothing measurable.
constexpr std::size_t kProgressRows = std::size_t(1) << 16;

// Device bytes per point besides the table, at most (see the header: the second
// buffers of gamma, filtered and pos are only held while their stages run).
constexpr std::size_t kBytesPerPoint =
    2 * 16 /*pos*/ + 16 /*origin*/ + 16 /*normal*/ + 2 * 32 /*gamma*/ + 2 * 16 /*filtered*/ +
    4 /*flags*/ + 4 /*scratch*/ + 8 /*marks, active*/ + 16 /*pos lo*/ + 4 /*jet shares*/;

// Points per host staging chunk when uploading positions and reading jets back, so that
// no host copy of a whole per-point array is made.
constexpr std::size_t kStagingPoints = std::size_t(1) << 16;

// Table bytes per upload chunk (see load_points).
constexpr std::size_t kUploadChunkBytes = std::size_t(16) << 20;

// Gives the whole pages inside [data, data + len) back to the system: their contents are
// no longer needed (Linux: they read as zeros afterwards, and the allocation stays
// valid). Elsewhere a no-op.
void discard_pages(const unsigned char* data, std::size_t len) {
#if defined(__linux__)
  const auto page = std::uintptr_t(sysconf(_SC_PAGESIZE));
  if (page == 0 || page == std::uintptr_t(-1)) return;
  const auto begin = (std::uintptr_t(data) + page - 1) / page * page;
  const auto end = (std::uintptr_t(data) + len) / page * page;
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_DONTNEED);
#else
  (void)data;
  (void)len;
#endif
}

}  // namespace

OpenCLBackend::OpenCLBackend(const BackendOptions& options)
    : device_(DeviceContext::get(select_device(options.opencl.device))),
      progress_(options.run.progress),
      lanes_(jet_lanes(device_->info(), options.opencl.lanes)),
      table_{device_, "table"},
      table_wide_{device_, "wide rows"},
      jet_wide_{device_, "jet shares"},
      counters_{device_, "counters"},
      flags_{device_, "flags"},
      scratch_{device_, "scratch"},
      marks_{device_, "marks"},
      active_{device_, "active"},
      bent_{device_, "bent"},
      pos_lo_{device_, "pos lo"},
      pos_{{device_, "pos"}, {device_, "pos"}},
      origin_{{device_, "origin"}, {device_, "origin"}},
      normal_{{device_, "normal"}, {device_, "normal"}},
      gamma_{{device_, "gamma"}, {device_, "gamma"}},
      filtered_{{device_, "filtered"}, {device_, "filtered"}} {
  counters_.reserve(4 * sizeof(cl_int));
  // Build both programs now (once per process; cached): a broken toolchain fails here,
  // where `auto` can still fall back, rather than in the middle of a pass.
  kernel("jets.cl", "pj_estimate_jets");
  kernel("filters.cl", "pj_filter_curvature");
}

OpenCLBackend::~OpenCLBackend() {
  // Buffers go back to the pool in the members' destructors; make sure nothing still
  // runs on them.
  clFinish(device_->queue());
}

std::string OpenCLBackend::name() const {
  return "opencl (" + device_->info().device_name + ", " + device_->info().platform_name + ")";
}

KernelHandle OpenCLBackend::kernel(const std::string& family, const char* name) {
  // Kernels take k as an argument: one program serves every k of its bucket.
  const int k_max =
      kernel_k_max(k_ > 0 ? k_ : 25, (device_->info().type & CL_DEVICE_TYPE_CPU) != 0);
  const std::string key = family + "/" + name + "/" + std::to_string(k_max);
  auto it = kernels_.find(key);
  if (it != kernels_.end()) return it->second;
  const std::string options = kernel_options(k_max, lanes_);
  KernelHandle kh = make_kernel(device_->program(family, options), name);
  kernels_.emplace(key, kh);
  return kh;
}

void OpenCLBackend::set_points(const Points& points, const NeighborTable& table) {
  load_points(points, table, nullptr);
}

void OpenCLBackend::set_points(const Points& points, NeighborTable&& table) {
  load_points(points, table, &table);
}

void OpenCLBackend::load_points(const Points& points, const NeighborTable& table,
                                NeighborTable* owned) {
  if (points.empty()) throw InputError("opencl backend: empty cloud");
  if (table.n != points.size() || table.k < 3 || table.base() < 3 || table.base() > table.k ||
      table.index.size() != table.n * std::size_t(table.k) || table.radius.size() != table.n ||
      (!table.jet_wide.empty() && table.jet_wide.size() != table.n))
    throw InputError("opencl backend: neighbour table does not match the points (" +
                     std::to_string(table.n) + " rows of " + std::to_string(table.k) + " for " +
                     std::to_string(points.size()) + " points)");
  if (points.size() > std::size_t(INT32_MAX) / 2)
    throw InputError("opencl backend: too many points for 32-bit indices");
  n_ = points.size();
  k_ = table.k;
  base_k_ = table.base();
  wide_k_ = table.k - table.base();
  have_jets_ = have_normals_ = false;
  table_released_ = false;

  // The table first, while the device holds nothing else of this pass: on a CPU device
  // (device memory is host memory) its host and device copies then coexist beside the
  // least other state. The table stays on the device when it fits beside the per-point
  // state; otherwise it is streamed in chunks of rows (the N x k table is the one
  // array that grows with k), and the host keeps it.
  const DeviceInfo& info = device_->info();
  const std::size_t row_bytes = std::size_t(k_) * sizeof(cl_int);
  const std::size_t state = n_ * kBytesPerPoint;
  const std::size_t usable = info.global_mem / 10 * 8;
  if (state >= usable)
    throw OpenCLError("clCreateBuffer", CL_MEM_OBJECT_ALLOCATION_FAILURE,
                      "the per-point state of " + std::to_string(n_) + " points (" +
                          std::to_string(state >> 20) + " MiB) does not fit " + info.device_name);
  std::size_t rows = std::min((usable - state), info.max_alloc) / row_bytes;
  if (max_table_rows_override_ > 0) rows = std::min(rows, max_table_rows_override_);
  rows = std::max<std::size_t>(rows, 1);
  table_resident_ = rows >= n_;
  table_rows_ = std::min(rows, n_);
  table_.reserve(table_rows_ * std::size_t(base_k_) * sizeof(cl_int));
  if (wide_k_ > 0) table_wide_.reserve(table_rows_ * std::size_t(wide_k_) * sizeof(cl_int));
  if (table_resident_) {
    table_host_ = std::vector<Index>();
    // In chunks: a handed-over host copy gives each chunk's pages back once uploaded, so
    // that on a CPU device (whose buffers are host memory too) the two copies of the
    // table never coexist whole (docs/benchmarks.md section 3: peak memory).
    const std::size_t chunk = std::max<std::size_t>(1, kUploadChunkBytes / row_bytes);
    for (std::size_t b = 0; b < n_; b += chunk) {
      const std::size_t e = std::min(n_, b + chunk);
      const Index* rows = table.index.data() + b * std::size_t(k_);
      upload_rows(rows, e - b, b);
      if (owned) discard_pages(reinterpret_cast<const unsigned char*>(rows), (e - b) * row_bytes);
    }
    if (owned) owned->index = std::vector<Index>();  // uploaded: the host copy goes
  } else if (owned) {
    table_host_ = std::move(owned->index);
  } else {
    table_host_ = table.index;
  }

  // Float coordinates relative to the bounding-box centre keep their digits wherever
  // the cloud sits in space.
  Vec3 lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!fixed_center_) center_ = 0.5 * (lo + hi);
  pos_cur_ = 0;
  pos_[0].reserve(n_ * sizeof(cl_float4));
  pos_lo_.reserve(n_ * sizeof(cl_float4));
  std::vector<cl_float4> host(std::min(n_, kStagingPoints)), rest(host.size());
  for (std::size_t b = 0; b < n_; b += host.size()) {
    const std::size_t e = std::min(n_, b + host.size());
    for (std::size_t i = b; i < e; ++i) {
      // w = r_i, the distance to the farthest neighbour (the robust spatial kernel's unit).
      const Vec3 d = points[i] - center_;
      const float ri = table.radius[i];
      cl_float4& h = host[i - b];
      h = {{float(d.x()), float(d.y()), float(d.z()), ri}};
      rest[i - b] = {{float(d.x() - double(h.s[0])), float(d.y() - double(h.s[1])),
                      float(d.z() - double(h.s[2])), 0.0f}};
    }
    pos_[0].write(host.data(), (e - b) * sizeof(cl_float4), b * sizeof(cl_float4));
    pos_lo_.write(rest.data(), (e - b) * sizeof(cl_float4), b * sizeof(cl_float4));
  }
  if (owned) owned->radius = std::vector<float>();
  // §3, "Scale": the jets' shares of the wider rows, the table's own or none (only rows
  // wider than N_k(i) have any).
  if (wide_k_ > 0) {
    jet_wide_.reserve(n_ * sizeof(cl_float));
    if (table.jet_wide.empty())
      jet_wide_.fill_zero(n_ * sizeof(cl_float));
    else
      jet_wide_.write(table.jet_wide.data(), n_ * sizeof(cl_float));
  }
  flags_.reserve(n_ * sizeof(cl_int));
  scratch_.reserve(n_ * sizeof(cl_float));
}

void OpenCLBackend::upload_rows(const Index* host, std::size_t rows, std::size_t first) {
  if (k_ == base_k_) {
    table_.write(host, rows * std::size_t(k_) * sizeof(cl_int),
                 first * std::size_t(k_) * sizeof(cl_int));
    return;
  }
  // Wider rows: split each into its first base_k_ entries and (while held) the rest.
  const std::size_t base = std::size_t(base_k_), wide = std::size_t(wide_k_);
  std::vector<cl_int> head(rows * base), tail(rows * wide);
  for (std::size_t r = 0; r < rows; ++r) {
    const Index* row = host + r * std::size_t(k_);
    std::copy(row, row + base, head.begin() + std::ptrdiff_t(r * base));
    std::copy(row + base, row + base + wide, tail.begin() + std::ptrdiff_t(r * wide));
  }
  table_.write(head.data(), head.size() * sizeof(cl_int), first * base * sizeof(cl_int));
  if (wide > 0)
    table_wide_.write(tail.data(), tail.size() * sizeof(cl_int), first * wide * sizeof(cl_int));
}

void OpenCLBackend::release_wide_rows() {
  cl_check(clFinish(device_->queue()), "clFinish", "release_wide_rows");
  table_wide_.release();
  jet_wide_.release();
  wide_k_ = 0;
}

void OpenCLBackend::release(Keep keep) {
  // Nothing runs on the buffers any more once the queue has drained.
  cl_check(clFinish(device_->queue()), "clFinish", "release");
  table_.release();
  table_wide_.release();
  wide_k_ = 0;
  table_host_ = std::vector<Index>();
  table_released_ = true;
  for (DeviceBuffer* b : {&jet_wide_, &pos_lo_, &scratch_, &marks_, &active_, &bent_, &filtered_[0],
                          &filtered_[1], &pos_[1 - pos_cur_], &origin_[1 - jet_cur_],
                          &normal_[1 - jet_cur_], &gamma_[1 - gamma_cur_]})
    b->release();
  have_normals_ = false;
  if (keep == Keep::Nothing) {
    for (DeviceBuffer* b :
         {&pos_[pos_cur_], &origin_[jet_cur_], &normal_[jet_cur_], &gamma_[gamma_cur_], &flags_})
      b->release();
    n_ = 0;
    have_jets_ = false;
  }
}

void OpenCLBackend::for_rows(std::string_view stage,
                             const std::function<void(int, int, int)>& launch, double offset,
                             double scale) {
  if (table_released_)
    throw InputError("opencl backend: " + std::string(stage) + " after release: set_points first");
  const std::size_t chunk = table_resident_ ? kProgressRows : table_rows_;
  for (std::size_t b = 0; b < n_; b += chunk) {
    const std::size_t e = std::min(n_, b + chunk);
    int table_row0 = 0;
    if (!table_resident_) {
      // Blocking write: the previous chunk's kernel has drained (clFinish below).
      upload_rows(table_host_.data() + b * std::size_t(k_), e - b, 0);
      table_row0 = int(b);
    }
    launch(int(b), int(e - b), table_row0);
    cl_check(clFinish(device_->queue()), "clFinish", std::string(stage));
    if (progress_ && !progress_(stage, offset + scale * double(e) / double(n_))) throw Cancelled();
  }
}

int OpenCLBackend::read_counter(int slot) {
  cl_int v = 0;
  counters_.read(&v, sizeof(v), std::size_t(slot) * sizeof(cl_int));
  return v;
}

void OpenCLBackend::require_points(const char* stage) const {
  if (n_ == 0) throw InputError(std::string("opencl backend: ") + stage + " before set_points");
}

void OpenCLBackend::require_jets(const char* stage) const {
  require_points(stage);
  if (!have_jets_)
    throw InputError(std::string("opencl backend: ") + stage + " before estimate_jets");
}

Points OpenCLBackend::read_points() {
  require_points("read_points");
  Points out(n_);
  std::vector<cl_float4> host(std::min(n_, kStagingPoints));
  for (std::size_t b = 0; b < n_; b += host.size()) {
    const std::size_t m = std::min(n_, b + host.size()) - b;
    pos_[pos_cur_].read(host.data(), m * sizeof(cl_float4), b * sizeof(cl_float4));
    for (std::size_t i = 0; i < m; ++i)
      out[b + i] = center_ + Vec3(host[i].s[0], host[i].s[1], host[i].s[2]);
  }
  return out;
}

std::vector<std::uint8_t> OpenCLBackend::read_point_flags() {
  require_jets("read_point_flags");
  std::vector<cl_int> flags(n_);
  flags_.read(flags.data(), n_ * sizeof(cl_int));  // blocking: after the stages' kernels
  return std::vector<std::uint8_t>(flags.begin(), flags.end());
}

JetSet OpenCLBackend::read_jets() {
  require_jets("read_jets");
  JetSet out;
  out.jets.resize(n_);
  out.degenerate = 0;
  out.sd = sd_;
  out.sigma_n = sigma_n_;
  visit_jets([&](std::size_t first, const std::vector<Jet>& jets) {
    for (std::size_t m = 0; m < jets.size(); ++m) {
      out.jets[first + m] = jets[m];
      out.degenerate += jets[m].degenerate ? 1 : 0;
    }
  });
  return out;
}

void OpenCLBackend::visit_jets(const JetVisitor& visit) {
  require_jets("read_jets");
  // The principal frames go into gamma's second buffer (2 float4 = one float8 per point):
  // it is free between stages, and a later curvature filter overwrites it whole.
  DeviceBuffer& principal = gamma_[1 - gamma_cur_];
  principal.reserve(2 * n_ * sizeof(cl_float4));
  KernelCall(kernel("jets.cl", "pj_jet_principal"), "pj_jet_principal")
      .arg(normal_[jet_cur_])
      .arg(gamma_[gamma_cur_])
      .arg(int(n_))
      .arg(principal)
      .enqueue_lanes(device_->queue(), n_, lanes_, device_->info());
  // Read back and converted a chunk at a time (blocking reads drain the kernel first).
  const std::size_t chunk = std::min(n_, kStagingPoints);
  std::vector<cl_float4> origin(chunk), normal(chunk), frames(2 * chunk);
  std::vector<cl_int> flags(chunk);
  std::vector<Jet> jets(chunk);
  for (std::size_t b = 0; b < n_; b += chunk) {
    const std::size_t m = std::min(n_, b + chunk) - b;
    origin_[jet_cur_].read(origin.data(), m * sizeof(cl_float4), b * sizeof(cl_float4));
    normal_[jet_cur_].read(normal.data(), m * sizeof(cl_float4), b * sizeof(cl_float4));
    principal.read(frames.data(), 2 * m * sizeof(cl_float4), 2 * b * sizeof(cl_float4));
    flags_.read(flags.data(), m * sizeof(cl_int), b * sizeof(cl_int));
    jets.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
      Jet& j = jets[i];
      auto v3 = [](const cl_float4& v) { return Vec3(v.s[0], v.s[1], v.s[2]); };
      j.origin = center_ + v3(origin[i]);
      j.offset = origin[i].s[3];
      const Vec3 ez = v3(normal[i]).normalized();
      Vec3 ex = v3(frames[2 * i + 1]);
      ex = (ex - ez * ez.dot(ex)).normalized();
      j.frame.col(0) = ex;
      j.frame.col(1) = ez.cross(ex);
      j.frame.col(2) = ez;
      j.k1 = frames[2 * i].s[0];
      j.k2 = frames[2 * i].s[1];
      j.set_log_quality(double(normal[i].s[3]));  // the device keeps ln q
      j.degenerate = (flags[i] & 1) != 0;
    }
    visit(b, jets);
  }
}

void OpenCLBackend::set_jets(const JetSet& jets) {
  require_points("set_jets");
  if (jets.jets.size() != n_)
    throw InputError("opencl backend: set_jets with " + std::to_string(jets.jets.size()) +
                     " jets for " + std::to_string(n_) + " points");
  std::vector<cl_float4> origin(n_), normal(n_);
  std::vector<cl_float8> gamma(n_);
  std::vector<cl_int> flags(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    const Jet& j = jets.jets[i];
    const Vec3 o = j.origin - center_;
    const Vec3 n = j.normal();
    const Mat3 g = j.gamma();
    origin[i] = {{float(o.x()), float(o.y()), float(o.z()), float(j.offset)}};
    normal[i] = {{float(n.x()), float(n.y()), float(n.z()), float(j.log_quality)}};
    gamma[i] = {{float(g(0, 0)), float(g(0, 1)), float(g(0, 2)), float(g(1, 1)), float(g(1, 2)),
                 float(g(2, 2)), 0.0f, 0.0f}};
    flags[i] = j.degenerate ? 1 : 0;
  }
  jet_cur_ = gamma_cur_ = 0;
  origin_[0].reserve(n_ * sizeof(cl_float4));
  normal_[0].reserve(n_ * sizeof(cl_float4));
  gamma_[0].reserve(n_ * sizeof(cl_float8));
  origin_[0].write(origin.data(), n_ * sizeof(cl_float4));
  normal_[0].write(normal.data(), n_ * sizeof(cl_float4));
  gamma_[0].write(gamma.data(), n_ * sizeof(cl_float8));
  flags_.write(flags.data(), n_ * sizeof(cl_int));
  sd_ = jets.sd;
  sigma_n_ = jets.sigma_n;
  have_jets_ = true;
  have_normals_ = false;
}

Points OpenCLBackend::read_filtered_normals() {
  require_jets("read_filtered_normals");
  if (!have_normals_)
    throw InputError("opencl backend: read_filtered_normals before filter_normals");
  std::vector<cl_float4> host(n_);
  filtered_[nrm_cur_].read(host.data(), n_ * sizeof(cl_float4));
  Points out(n_);
  for (std::size_t i = 0; i < n_; ++i)
    out[i] = Vec3(host[i].s[0], host[i].s[1], host[i].s[2]).normalized();
  return out;
}

void OpenCLBackend::set_filtered_normals(const Points& normals) {
  require_jets("set_filtered_normals");
  if (normals.size() != n_)
    throw InputError("opencl backend: set_filtered_normals with " + std::to_string(normals.size()) +
                     " normals for " + std::to_string(n_) + " points");
  std::vector<cl_float4> host(n_);
  for (std::size_t i = 0; i < n_; ++i)
    host[i] = {{float(normals[i].x()), float(normals[i].y()), float(normals[i].z()), 0.0f}};
  nrm_cur_ = 0;
  filtered_[0].reserve(n_ * sizeof(cl_float4));
  filtered_[0].write(host.data(), n_ * sizeof(cl_float4));
  have_normals_ = true;
}

}  // namespace pointjet::detail

namespace pointjet {

std::unique_ptr<Backend> make_opencl_backend(const BackendOptions& options) {
  return std::make_unique<detail::OpenCLBackend>(options);
}

}  // namespace pointjet
