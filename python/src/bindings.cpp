// pointjet._pointjet: the presets and the file formats for NumPy (nanobind). The public
// API (keyword arguments, Cloud, Result, tqdm) is python/pointjet/__init__.py; this
// module takes already checked arrays and hands back arrays that own the library's
// buffers.
//
// Memory: an input array is read in place (a PointsView of the NumPy buffer, float64 or
// float32: no copy, no conversion); the library writes its outputs into vectors it
// allocates, and every output array owns one of them (moved, not copied).
//
// Threads: the preset runs on a worker thread with the GIL released. The calling thread
// waits for it, calls the Python progress callable with the latest (stage, fraction),
// and checks for signals every few milliseconds, so that Ctrl-C cancels the run through
// the library's progress callback and the call raises KeyboardInterrupt.
#include "params.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>
#include <pointjet/pipeline.hpp>
#include <pointjet/tiles.hpp>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/string_view.h>
#include <nanobind/stl/vector.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace nb = nanobind;
using namespace nb::literals;

namespace pointjet::python {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Points must be packed xyz doubles");

using Array = nb::ndarray<nb::numpy, double>;
template <class T>
using Input = nb::ndarray<const T, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;

// An array that owns `v` (moved onto the heap, freed with the array).
template <class T>
Array owning(std::vector<T>&& v) {
  auto* heap = new std::vector<T>(std::move(v));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  if constexpr (std::is_same_v<T, Vec3>) {
    return Array(reinterpret_cast<double*>(heap->data()), {heap->size(), 3}, owner);
  } else {
    return Array(heap->data(), {heap->size()}, owner);
  }
}

template <class T>
nb::object owning_or_none(std::vector<T>&& v) {
  if (v.empty()) return nb::none();
  return nb::cast(owning(std::move(v)));
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// What the worker shares with the waiting thread.
struct Channel {
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  bool fresh = false;  // a progress update the caller has not shown yet
  std::string stage;
  double fraction = 0;
  std::atomic<bool> stop{false};
};

// Runs `work` on a worker thread with the GIL released; see the header comment. A
// Python exception raised meanwhile (KeyboardInterrupt, an error in the progress
// callable) stops the work and is raised here; so is the worker's own exception.
template <class Work>
void run_releasing_gil(Work work, nb::object progress) {
  auto channel = std::make_shared<Channel>();
  std::exception_ptr failure;
  std::unique_ptr<nb::python_error> python_failure;
  const bool has_progress = !progress.is_none();
  ProgressCallback callback = [channel](std::string_view stage, double fraction) {
    {
      std::lock_guard<std::mutex> lock(channel->mu);
      channel->stage.assign(stage.data(), stage.size());
      channel->fraction = fraction;
      channel->fresh = true;
    }
    channel->cv.notify_one();
    return !channel->stop.load();
  };
  {
    nb::gil_scoped_release release;
    std::thread worker([&] {
      try {
        work(callback);
      } catch (...) {
        failure = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(channel->mu);
        channel->done = true;
      }
      channel->cv.notify_one();
    });
    for (;;) {
      std::unique_lock<std::mutex> lock(channel->mu);
      channel->cv.wait_for(lock, std::chrono::milliseconds(20),
                           [&] { return channel->done || channel->fresh; });
      const bool done = channel->done;
      const bool show = channel->fresh && has_progress && !python_failure;
      const std::string stage = channel->stage;
      const double fraction = channel->fraction;
      channel->fresh = false;
      lock.unlock();
      if (!python_failure) {
        nb::gil_scoped_acquire acquire;
        try {
          if (PyErr_CheckSignals() != 0) throw nb::python_error();
          if (show) {
            nb::object answer = progress(stage, fraction);
            // None (a callable that returns nothing) goes on; False stops.
            if (!answer.is_none() && !PyObject_IsTrue(answer.ptr())) channel->stop = true;
          }
        } catch (nb::python_error& e) {
          python_failure = std::make_unique<nb::python_error>(std::move(e));
          channel->stop = true;
        }
      }
      if (done) break;
    }
    worker.join();
  }
  if (python_failure) {
    python_failure->restore();
    throw nb::python_error();
  }
  if (failure) std::rethrow_exception(failure);
}

nb::dict report_dict(const Report& r, double library_seconds) {
  nb::dict d;
  d["backend"] = r.backend;
  d["points"] = r.points;
  d["passes"] = r.passes;
  d["sd"] = r.sd;
  d["sigma_n"] = r.sigma_n;
  d["noise_ratio"] = r.noise_ratio;
  d["degenerate"] = r.degenerate;
  d["underflowed"] = r.underflowed;
  d["missed_rays"] = r.missed_rays;
  d["k"] = r.k;
  d["k_before_residuals"] = r.k_before_residuals;
  d["residual_coherence"] = r.residual_coherence;
  d["base_rounds"] = r.base_rounds;
  d["fewer_rounds"] = r.fewer_rounds;
  nb::dict times;
  for (const StageTime& t : r.timings) times[t.stage.c_str()] = t.seconds;
  d["timings"] = times;
  d["library_seconds"] = library_seconds;
  return d;
}

// The preset on `points`, read in place; the dict holds the outputs and the report.
template <class T>
nb::dict filter(const std::string& preset_name, const Input<T>& points, const nb::dict& kwargs,
                nb::object progress) {
  const Preset preset = preset_from_string(preset_name);
  const SettingsPtr settings = settings_from_kwargs(preset, kwargs);
  Cloud cloud;
  Report report;
  Points d2;
  double library_seconds = 0;
  const void* viewed = nullptr;
  run_releasing_gil(
      [&](const ProgressCallback& callback) {
        const PointsView view(points.data(), points.shape(0));
        viewed = view.data();
        const auto t = std::chrono::steady_clock::now();
        report = run_preset(*settings, view, cloud, callback);
        library_seconds = seconds_since(t);
        // d2 completes the right-handed frame (d1, d2, normal).
        d2.resize(cloud.size());
        for (std::size_t i = 0; i < d2.size(); ++i) d2[i] = cloud.normals[i].cross(cloud.d1[i]);
      },
      progress);
  nb::dict out;
  // Where the library's buffers and the input lie, for the zero-copy tests.
  nb::dict addresses;
  addresses["input"] = reinterpret_cast<std::uintptr_t>(points.data());
  addresses["viewed"] = reinterpret_cast<std::uintptr_t>(viewed);  // what the library read
  addresses["points"] = reinterpret_cast<std::uintptr_t>(cloud.positions.data());
  addresses["normals"] = reinterpret_cast<std::uintptr_t>(cloud.normals.data());
  addresses["quality"] = reinterpret_cast<std::uintptr_t>(cloud.quality.data());
  out["addresses"] = addresses;
  out["points"] = owning(std::move(cloud.positions));
  out["normals"] = owning(std::move(cloud.normals));
  out["k1"] = owning(std::move(cloud.k1));
  out["k2"] = owning(std::move(cloud.k2));
  out["d1"] = owning(std::move(cloud.d1));
  out["d2"] = owning(std::move(d2));
  out["quality"] = owning(std::move(cloud.quality));
  out["report"] = report_dict(report, library_seconds);
  return out;
}

// ---- files ---------------------------------------------------------------------------

nb::dict cloud_dict(Cloud&& c) {
  nb::dict d;
  d["positions"] = owning(std::move(c.positions));
  d["normals"] = owning_or_none(std::move(c.normals));
  d["k1"] = owning_or_none(std::move(c.k1));
  d["k2"] = owning_or_none(std::move(c.k2));
  d["d1"] = owning_or_none(std::move(c.d1));
  d["quality"] = owning_or_none(std::move(c.quality));
  nb::list extras;
  for (ExtraProperty& e : c.extras)
    extras.append(nb::make_tuple(e.name, e.type, owning(std::move(e.values))));
  d["extras"] = extras;
  return d;
}

nb::dict read_file(const std::string& path, const std::string& format) {
  Cloud c;
  {
    nb::gil_scoped_release release;
    if (path.size() > 5 && path.compare(path.size() - 5, 5, ".conf") == 0 && format == "auto")
      c = merge_stanford_conf(path);
    else
      c = read_cloud(path, file_format_from_string(format));
  }
  return cloud_dict(std::move(c));
}

// Columns of the Python Cloud, already float64 and C-contiguous (the Python layer
// converts); None for an absent one.
using Column3 = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using Column1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

Points points_or_empty(const std::optional<Column3>& a) {
  if (!a) return {};
  Points out(a->shape(0));
  if (!out.empty()) std::memcpy(static_cast<void*>(out.data()), a->data(), out.size() * 24);
  return out;
}

std::vector<double> values_or_empty(const std::optional<Column1>& a) {
  if (!a) return {};
  return std::vector<double>(a->data(), a->data() + a->shape(0));
}

void write_file(const std::string& path, const Column3& positions,
                const std::optional<Column3>& normals, const std::optional<Column1>& k1,
                const std::optional<Column1>& k2, const std::optional<Column3>& d1,
                const std::optional<Column1>& quality, const nb::list& extras,
                const std::string& format, bool ascii, const std::string& precision,
                bool directions) {
  Cloud c;
  c.positions = points_or_empty(positions);
  c.normals = points_or_empty(normals);
  c.k1 = values_or_empty(k1);
  c.k2 = values_or_empty(k2);
  c.d1 = points_or_empty(d1);
  c.quality = values_or_empty(quality);
  for (nb::handle item : extras) {
    auto t = nb::cast<nb::tuple>(item);
    ExtraProperty e;
    e.name = nb::cast<std::string>(t[0]);
    e.type = nb::cast<std::string>(t[1]);
    e.values = values_or_empty(nb::cast<Column1>(t[2]));
    c.extras.push_back(std::move(e));
  }
  WriteOptions w;
  w.format = format == "auto" ? file_format_from_path(path) : file_format_from_string(format);
  w.ply_encoding = ascii ? PlyEncoding::Ascii : PlyEncoding::BinaryLittleEndian;
  w.pcd_encoding = ascii ? PcdEncoding::Ascii : PcdEncoding::Binary;
  if (precision == "auto")
    w.precision = Precision::Auto;
  else if (precision == "float")
    w.precision = Precision::Float;
  else if (precision == "double")
    w.precision = Precision::Double;
  else
    throw InputError("precision must be \"auto\", \"float\" or \"double\", not '" + precision +
                     "'");
  w.principal_directions = directions;
  nb::gil_scoped_release release;
  write_cloud(c, path, w);
}

// ---- tiles (python/pointjet/dask.py) -------------------------------------------------
// A plan travels to the workers as a plain dict (picklable); the keywords travel with it.

nb::dict plan_dict(const TilePlan& plan) {
  const FixedScales& f = plan.preset.params.fixed;
  nb::dict d;
  d["centre"] = nb::make_tuple(f.frame.centre.x(), f.frame.centre.y(), f.frame.centre.z());
  d["scale"] = f.frame.scale;
  d["k"] = f.k;
  // §12: the preset's k where the residuals changed it (the jets' rows follow it) and the
  // output jets' k where they grew it.
  d["neighbors_k"] = plan.preset.params.neighbors.k;
  d["output_k"] = f.output_k;
  nb::list passes;
  for (const PassMeasures& m : f.passes)
    passes.append(nb::make_tuple(m.sd, m.sigma_n, m.sigma_c, m.curvature_median, m.spread_median));
  d["passes"] = passes;
  d["lo"] = nb::make_tuple(plan.lo.x(), plan.lo.y(), plan.lo.z());
  d["hi"] = nb::make_tuple(plan.hi.x(), plan.hi.y(), plan.hi.z());
  d["size"] = plan.size;
  d["nx"] = plan.nx;
  d["ny"] = plan.ny;
  d["halo"] = plan.halo;
  d["hops"] = plan.report.hops;
  d["radius"] = plan.report.radius;
  d["sample_points"] = plan.report.sample_points;
  d["sd"] = plan.report.scales.sd;
  d["noise_ratio"] = plan.report.scales.noise_ratio;
  return d;
}

Vec3 vec3_of(const nb::handle& t) {
  auto v = nb::cast<nb::tuple>(t);
  return Vec3(nb::cast<double>(v[0]), nb::cast<double>(v[1]), nb::cast<double>(v[2]));
}

TilePlan plan_of(const Settings& settings, const nb::dict& d) {
  TilePlan plan;
  plan.preset = tiled_params(settings);
  FixedScales& f = plan.preset.params.fixed;
  f.has_frame = true;
  f.frame.centre = vec3_of(d["centre"]);
  f.frame.scale = nb::cast<double>(d["scale"]);
  f.k = nb::cast<int>(d["k"]);
  plan.preset.params.neighbors.k = nb::cast<int>(d["neighbors_k"]);
  f.output_k = nb::cast<int>(d["output_k"]);
  for (nb::handle h : nb::cast<nb::list>(d["passes"])) {
    auto t = nb::cast<nb::tuple>(h);
    f.passes.push_back({nb::cast<double>(t[0]), nb::cast<double>(t[1]), nb::cast<double>(t[2]),
                        nb::cast<double>(t[3]), nb::cast<double>(t[4])});
  }
  plan.lo = vec3_of(d["lo"]);
  plan.hi = vec3_of(d["hi"]);
  plan.size = nb::cast<double>(d["size"]);
  plan.nx = nb::cast<int>(d["nx"]);
  plan.ny = nb::cast<int>(d["ny"]);
  plan.halo = nb::cast<double>(d["halo"]);
  return plan;
}

nb::dict plan_tiles_py(const std::string& preset, const std::string& path, const nb::dict& kwargs,
                       double size, std::size_t memory, std::size_t sample_points) {
  const SettingsPtr settings = settings_from_kwargs(preset_from_string(preset), kwargs);
  TileParams tp;
  tp.size = size;
  tp.memory = memory;
  tp.sample_points = sample_points;
  TilePlan plan;
  std::size_t n = 0;
  {
    nb::gil_scoped_release release;
    std::unique_ptr<PointReader> reader = open_point_reader(path);
    n = reader->size();
    plan = plan_tiles(*reader, tiled_params(*settings), tp, backend_options(*settings));
  }
  nb::dict d = plan_dict(plan);
  d["points"] = n;
  return d;
}

nb::dict filter_tile_py(const std::string& preset, const std::string& path, const nb::dict& kwargs,
                        const nb::dict& plan_d, int ix, int iy, const std::string& part) {
  const SettingsPtr settings = settings_from_kwargs(preset_from_string(preset), kwargs);
  const TilePlan plan = plan_of(*settings, plan_d);
  TileReport r;
  double seconds = 0;
  {
    nb::gil_scoped_release release;
    const auto t = std::chrono::steady_clock::now();
    std::unique_ptr<PointReader> reader = open_point_reader(path);
    std::unique_ptr<PointWriter> writer = part_point_writer(part);
    r = filter_tile(*reader, *writer, plan, ix, iy, backend_options(*settings));
    writer->commit();
    seconds = seconds_since(t);
  }
  nb::dict d;
  d["points"] = r.points;
  d["loaded"] = r.largest_tile;
  d["degenerate"] = r.degenerate;
  d["underflowed"] = r.underflowed;
  d["missed_rays"] = r.missed_rays;
  d["seconds"] = seconds;
  return d;
}

std::size_t merge_tiles_py(const std::vector<std::string>& parts, const std::string& output,
                           std::size_t n) {
  nb::gil_scoped_release release;
  std::unique_ptr<PointWriter> writer = ply_point_writer(output, n);
  std::size_t total = 0;
  for (const std::string& p : parts) total += merge_part(p, *writer);
  writer->commit();
  return total;
}

// The Python exception classes (python/pointjet/_errors.py), looked up once.
struct ErrorTypes {
  nb::object error, input, opencl, cancelled;
};
ErrorTypes& error_types() {
  static ErrorTypes* t = [] {
    nb::module_ m = nb::module_::import_("pointjet._errors");
    return new ErrorTypes{m.attr("Error"), m.attr("InputError"), m.attr("OpenCLError"),
                          m.attr("Cancelled")};
  }();
  return *t;
}

void raise(const nb::object& type, const char* message) { PyErr_SetString(type.ptr(), message); }

void translate(const std::exception_ptr& p, void*) {
  ErrorTypes& t = error_types();
  try {
    std::rethrow_exception(p);
  } catch (const OpenCLError& e) {
    nb::object exc = t.opencl(e.what());
    exc.attr("call") = e.call;
    exc.attr("code") = e.code;
    exc.attr("build_log") = e.build_log;
    PyErr_SetObject(t.opencl.ptr(), exc.ptr());
  } catch (const InputError& e) {
    raise(t.input, e.what());
  } catch (const Cancelled& e) {
    raise(t.cancelled, e.what());
  } catch (const Error& e) {
    raise(t.error, e.what());
  }
}

}  // namespace
}  // namespace pointjet::python

NB_MODULE(_pointjet, m) {
  using namespace pointjet;
  using namespace pointjet::python;
  m.doc() = "pointjet's compiled core; use the functions of the pointjet package.";
  nb::register_exception_translator(translate);

  m.def("filter", &filter<double>, "preset"_a, "points"_a.noconvert(), "kwargs"_a,
        "progress"_a.none(),
        "Runs a preset on an (n, 3) float64 array, read in place; returns outputs and report.");
  m.def("filter", &filter<float>, "preset"_a, "points"_a.noconvert(), "kwargs"_a,
        "progress"_a.none(), "The same for float32 input.");
  m.def(
      "defaults",
      [](const std::string& preset) { return default_kwargs(preset_from_string(preset)); },
      "preset"_a, "The keywords of a preset with the library's defaults.");
  // For the tests of the exception translation (an OpenCL build log cannot be provoked).
  m.def("_raise", [](const std::string& what, const std::string& message, const std::string& log) {
    if (what == "opencl") throw OpenCLError("clBuildProgram", -11, message, log);
    if (what == "input") throw InputError(message);
    if (what == "cancelled") throw Cancelled();
    throw Error(message);
  });
  m.def("read", &read_file, "path"_a, "format"_a = "auto");
  m.def("plan_tiles", &plan_tiles_py, "preset"_a, "path"_a, "kwargs"_a, "size"_a, "memory"_a,
        "sample_points"_a, "Scans a file, measures the scales on a sample, plans the tiles.");
  m.def("filter_tile", &filter_tile_py, "preset"_a, "path"_a, "kwargs"_a, "plan"_a, "ix"_a, "iy"_a,
        "part"_a, "Filters one tile of a plan into a part file.");
  m.def("merge_tiles", &merge_tiles_py, "parts"_a, "output"_a, "points"_a,
        "Writes the part files into one binary PLY in input order.");
  m.def("write", &write_file, "path"_a, "positions"_a.noconvert(), "normals"_a.noconvert().none(),
        "k1"_a.noconvert().none(), "k2"_a.noconvert().none(), "d1"_a.noconvert().none(),
        "quality"_a.noconvert().none(), "extras"_a, "format"_a, "ascii"_a, "precision"_a,
        "directions"_a);
}
