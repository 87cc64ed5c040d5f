// Tiled runs (tiles.hpp): the scales from a sample, the halo from the method, then each
// tile with its halo through the in-core preset, its own points to the writer.
#include <pointjet/errors.hpp>
#include <pointjet/neighbors.hpp>
#include <pointjet/tiles.hpp>

#include <algorithm>
#include <cmath>

#include <unistd.h>

namespace pointjet {
namespace {

struct Bounds {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  std::size_t n = 0;
};

Bounds scan_bounds(PointReader& reader, std::size_t chunk_points) {
  Bounds b;
  Points chunk;
  reader.rewind();
  bool first = true;
  while (reader.read(chunk, chunk_points) > 0) {
    for (const Vec3& p : chunk) {
      if (!p.allFinite())
        throw InputError("point " + std::to_string(b.n) + " has a NaN or infinite coordinate");
      if (first) b.lo = b.hi = p;
      first = false;
      b.lo = b.lo.cwiseMin(p);
      b.hi = b.hi.cwiseMax(p);
      ++b.n;
    }
  }
  return b;
}

// The points whose x and y lie in [x0, x1] x [y0, y1], with their input indices.
struct Block {
  Points points;
  std::vector<std::uint64_t> index;
};

Block read_block(PointReader& reader, double x0, double x1, double y0, double y1,
                 std::size_t chunk_points) {
  Block b;
  Points chunk;
  reader.rewind();
  std::uint64_t i = 0;
  while (reader.read(chunk, chunk_points) > 0) {
    for (const Vec3& p : chunk) {
      if (p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1) {
        b.points.push_back(p);
        b.index.push_back(i);
      }
      ++i;
    }
  }
  // A tile is the largest allocation of the run: free the growth's spare capacity (up to
  // as much again) before the preset's buffers come.
  b.points.shrink_to_fit();
  b.index.shrink_to_fit();
  return b;
}

// The working frame of §16 for the whole cloud (the same expressions as the pipeline's).
WorkingFrame frame_of(const Bounds& b) {
  WorkingFrame f;
  f.centre = 0.5 * b.lo + 0.5 * b.hi;
  const double half = (0.5 * b.hi - 0.5 * b.lo).maxCoeff();
  if (half > 0 && std::isfinite(half)) f.scale = half;
  return f;
}

Report run_preset(const TiledParams& t, const PresetParams& p, const PointsView& points, Cloud& out,
                  const BackendOptions& backend) {
  switch (t.preset) {
    case TiledPreset::Denoise:
      return denoise(points, out, p, backend);
    case TiledPreset::Smooth: {
      SmoothParams s;
      static_cast<PresetParams&>(s) = p;
      s.passes = t.passes;
      return smooth(points, out, s, backend);
    }
    case TiledPreset::Jets: {
      JetsParams j;
      static_cast<PresetParams&>(j) = p;
      j.filter = t.filter_jets;
      return compute_jets(points, out, j, backend);
    }
  }
  throw InputError("unknown tiled preset");
}

// (filter, move) of each pass of the preset (§10).
std::vector<std::pair<bool, bool>> passes_of(const TiledParams& t) {
  switch (t.preset) {
    case TiledPreset::Denoise:
      return {{true, true}, {true, true}};
    case TiledPreset::Smooth:
      return std::vector<std::pair<bool, bool>>(std::size_t(std::max(1, t.passes)), {true, true});
    case TiledPreset::Jets:
      return {{t.filter_jets, false}};
  }
  return {};
}

// How many neighbourhood hops separate a point's output from the inputs it depends on
// (§10): per pass, the table and the jets one (a row holds the points within r_i), the
// curvature filter one, each normal round one (§9: round r reads round r - 1 of the
// neighbours), the point filter one; the next pass's table reads the moved points, and
// the output jets of denoise and smooth read the last pass's.
int hops_of(const TiledParams& t, const Report& sample) {
  const auto passes = passes_of(t);
  const double scan_ratio = sample.measures.empty() || !(sample.measures[0].sd > 0)
                                ? 0.0
                                : sample.measures[0].sigma_n / sample.measures[0].sd;
  int hops = 0;
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const PassMeasures& m = sample.measures[std::min(i, sample.measures.size() - 1)];
    const FilterParams fp = adapt_filters_to_noise(t.params.filters, m.sigma_n / m.sd, scan_ratio);
    const int rounds = fp.profile == Profile::Robust ? fp.rounds.iterations : 1;
    hops += 1;
    if (passes[i].first) hops += (fp.filter_curvature ? 1 : 0) + rounds;
    if (passes[i].second) hops += 1;
  }
  // §10 step 7: denoise and smooth fit their output jets on the last pass's moved points.
  if (t.preset != TiledPreset::Jets) hops += 1;
  return hops;
}

// The largest candidate radius of the sample's interior points (the points farther than
// a few neighbourhoods from the sample's sides, whose rows are complete): the 2k nearest
// in the robust profile with sheets (§1, "Sheets"), else the k nearest.
double sample_radius(const Points& sample, const TiledParams& t, int k, double x0, double x1,
                     double y0, double y1, int threads) {
  const PresetParams& p = t.params;
  const bool sheets = p.filters.profile == Profile::Robust && p.neighbors.sheet_separation > 0;
  const int kk = int(std::min<std::size_t>(std::size_t(sheets ? 2 * k : k), sample.size()));
  const NeighborTable table = build_neighbors(sample, kk, threads);
  std::vector<float> r(table.radius.begin(), table.radius.end());
  std::vector<float> sorted = r;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2),
                   sorted.end());
  const double border = 3.0 * double(sorted[sorted.size() / 2]);
  double largest = 0;
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const Vec3& q = sample[i];
    const bool inside =
        q.x() - x0 > border && x1 - q.x() > border && q.y() - y0 > border && y1 - q.y() > border;
    if (inside || sample.size() < 1000) largest = std::max(largest, double(r[i]));
  }
  return largest > 0 ? largest : double(*std::max_element(r.begin(), r.end()));
}

int tile_of(double v, double lo, double size, int count) {
  const double f = std::floor((v - lo) / size);
  return int(std::min(double(count - 1), std::max(0.0, f)));
}

}  // namespace

std::size_t default_memory_budget() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return std::size_t(4) << 30;
  return std::size_t(pages) * std::size_t(page) / 2;
}

TilePlan plan_tiles(PointReader& reader, const TiledParams& preset, const TileParams& tiles,
                    const BackendOptions& backend) {
  if (!(tiles.size >= 0) || !std::isfinite(tiles.size))
    throw InputError("the tile size must be a finite number, 0 (auto) or more");
  if (tiles.chunk_points == 0 || tiles.sample_points < 1000)
    throw InputError("tiles: chunk_points must be positive and sample_points at least 1000");
  if (!(tiles.bytes_per_point > 0) || !(tiles.radius_margin >= 1))
    throw InputError("tiles: bytes_per_point must be positive and radius_margin at least 1");
  if (preset.preset == TiledPreset::Smooth && preset.passes < 1)
    throw InputError("passes must be at least 1");
  const Bounds b = scan_bounds(reader, tiles.chunk_points);
  if (b.n < std::size_t(std::max(3, preset.params.neighbors.k)))
    throw InputError("the cloud has " + std::to_string(b.n) +
                     " points, fewer than k = " + std::to_string(preset.params.neighbors.k));
  TilePlan plan;
  plan.preset = preset;
  plan.lo = b.lo;
  plan.hi = b.hi;
  const WorkingFrame frame = frame_of(b);

  // The sample: a block at the centre of the cloud in x-y holding about sample_points
  // (grown where the centre is empty), filtered in the whole cloud's frame.
  const Vec3 extent = b.hi - b.lo;
  const double area = std::max(extent.x() * extent.y(), 1e-300);
  double side = std::sqrt(area * double(tiles.sample_points) / double(b.n));
  const Vec3 c = 0.5 * b.lo + 0.5 * b.hi;
  Block sample;
  for (int attempt = 0;; ++attempt) {
    if (b.n <= tiles.sample_points) side = std::max(extent.x(), extent.y()) * 2 + 1;
    sample = read_block(reader, c.x() - side / 2, c.x() + side / 2, c.y() - side / 2,
                        c.y() + side / 2, tiles.chunk_points);
    if (sample.points.size() >= tiles.sample_points / 2 || sample.points.size() == b.n ||
        attempt == 8)
      break;
    side *= 1.5;
  }
  PresetParams sp = preset.params;
  sp.fixed = FixedScales{};
  sp.fixed.has_frame = true;
  sp.fixed.frame = frame;
  Cloud sample_out;
  const Report sr = run_preset(preset, sp, PointsView(sample.points), sample_out, backend);

  plan.preset.params.fixed.has_frame = true;
  plan.preset.params.fixed.frame = frame;
  plan.preset.params.fixed.k = sr.k;
  // §12, residual coherence: the sample's runs at a smaller or larger k were the preset at
  // that k, the jets' rows included; so are the tiles'. A grown k keeps its output jets at
  // the k the rules chose.
  if (sr.k_before_residuals > 0 && sr.k != sr.k_before_residuals)
    plan.preset.params.neighbors.k = sr.k;
  if (sr.k_before_residuals > 0 && sr.k > sr.k_before_residuals)
    plan.preset.params.fixed.output_k = sr.k_before_residuals;
  plan.preset.params.fixed.base_rounds = sr.base_rounds;
  plan.preset.params.fixed.passes = sr.measures;

  TileReport& rep = plan.report;
  rep.scales = sr;
  rep.sample_points = sample.points.size();
  rep.hops = hops_of(preset, sr);
  rep.radius = tiles.radius_margin * sample_radius(sample.points, preset, sr.k, c.x() - side / 2,
                                                   c.x() + side / 2, c.y() - side / 2,
                                                   c.y() + side / 2, backend.run.threads);
  rep.halo = double(rep.hops) * rep.radius;
  plan.halo = rep.halo;

  // The tile size: given, or from the memory budget (one tile when the cloud fits).
  const double span = std::max({extent.x(), extent.y(), 1e-300});
  double size = tiles.size;
  if (size <= 0) {
    const std::size_t memory = tiles.memory > 0 ? tiles.memory : default_memory_budget();
    const double budget = double(memory) / tiles.bytes_per_point;
    if (double(b.n) <= budget) {
      size = span;
    } else {
      const double density = double(b.n) / area;
      size = std::sqrt(budget / density) - 2 * rep.halo;
      if (!(size > rep.halo))
        throw InputError("the memory budget holds " + std::to_string(std::size_t(budget)) +
                         " points: too few for a tile and its halo (" + std::to_string(rep.halo) +
                         " wide); raise --memory");
    }
  }
  plan.size = size;
  plan.nx = std::max(1, int(std::ceil(extent.x() / size)));
  plan.ny = std::max(1, int(std::ceil(extent.y() / size)));
  if (double(plan.nx) * double(plan.ny) > 1e7)
    throw InputError("the tile size gives more than 10^7 tiles: choose a larger one");
  rep.tile_size = size;
  return plan;
}

TileReport filter_tile(PointReader& reader, PointWriter& writer, const TilePlan& plan, int ix,
                       int iy, const BackendOptions& backend, std::size_t chunk_points) {
  TileReport rep;
  const double x0 = plan.lo.x() + plan.size * ix, y0 = plan.lo.y() + plan.size * iy;
  const double h = plan.halo;
  Block block =
      read_block(reader, x0 - h, x0 + plan.size + h, y0 - h, y0 + plan.size + h, chunk_points);
  auto is_own = [&](const Vec3& p) {
    return tile_of(p.x(), plan.lo.x(), plan.size, plan.nx) == ix &&
           tile_of(p.y(), plan.lo.y(), plan.size, plan.ny) == iy;
  };
  // The own points' places in the block and their input indices, sized exactly; the
  // block's indices are not needed past them.
  const std::size_t n_own =
      std::size_t(std::count_if(block.points.begin(), block.points.end(), is_own));
  if (n_own == 0) return rep;
  std::vector<std::size_t> own;
  std::vector<std::uint64_t> index;
  own.reserve(n_own);
  index.reserve(n_own);
  for (std::size_t m = 0; m < block.points.size(); ++m)
    if (is_own(block.points[m])) {
      own.push_back(m);
      index.push_back(block.index[m]);
    }
  const std::size_t loaded = block.index.size();
  block.index = std::vector<std::uint64_t>{};
  const int k = plan.preset.params.fixed.k;
  if (block.points.size() < std::size_t(std::max(k, plan.preset.params.neighbors.k)))
    throw InputError("tile (" + std::to_string(ix) + ", " + std::to_string(iy) + ") holds " +
                     std::to_string(block.points.size()) +
                     " points with its halo, fewer than k: choose larger tiles");
  // In place, as the in-core presets run: the outputs replace the block's positions
  // (no second position array), and the own points are then moved to the front of the
  // outputs (no copy of them): a tile holds about what an in-core run of its points does.
  Cloud out;
  out.positions = std::move(block.points);
  const Report r =
      run_preset(plan.preset, plan.preset.params, PointsView(out.positions), out, backend);
  for (std::size_t m = 0; m < own.size(); ++m) {
    const std::size_t i = own[m];  // i >= m: own is increasing
    out.positions[m] = out.positions[i];
    out.normals[m] = out.normals[i];
    out.k1[m] = out.k1[i];
    out.k2[m] = out.k2[i];
    out.quality[m] = out.quality[i];
  }
  for (Points* v : {&out.positions, &out.normals}) v->resize(own.size());
  for (std::vector<double>* v : {&out.k1, &out.k2, &out.quality}) v->resize(own.size());
  out.d1 = Points{};  // the writers do not take it
  out.extras.clear();
  writer.write(index, out);
  rep.tiles = 1;
  rep.largest_tile = loaded;
  rep.points = own.size();
  rep.degenerate = r.degenerate;
  rep.underflowed = r.underflowed;
  rep.missed_rays = r.missed_rays;
  return rep;
}

TileReport filter_tiled(PointReader& reader, PointWriter& writer, const TiledParams& preset,
                        const TileParams& tiles, const BackendOptions& backend) {
  const TilePlan plan = plan_tiles(reader, preset, tiles, backend);
  TileReport rep = plan.report;
  for (int iy = 0; iy < plan.ny; ++iy)
    for (int ix = 0; ix < plan.nx; ++ix) {
      const TileReport t = filter_tile(reader, writer, plan, ix, iy, backend, tiles.chunk_points);
      rep.tiles += t.tiles;
      rep.largest_tile = std::max(rep.largest_tile, t.largest_tile);
      rep.points += t.points;
      rep.degenerate += t.degenerate;
      rep.underflowed += t.underflowed;
      rep.missed_rays += t.missed_rays;
    }
  writer.commit();
  return rep;
}

namespace {

class MemoryReader : public PointReader {
 public:
  explicit MemoryReader(const Points& points) : points_(points) {}
  std::size_t size() const override { return points_.size(); }
  void rewind() override { next_ = 0; }
  std::size_t read(Points& chunk, std::size_t max) override {
    const std::size_t m = std::min(max, points_.size() - next_);
    chunk.assign(points_.begin() + std::ptrdiff_t(next_),
                 points_.begin() + std::ptrdiff_t(next_ + m));
    next_ += m;
    return m;
  }

 private:
  const Points& points_;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<PointReader> points_reader(const Points& points) {
  return std::make_unique<MemoryReader>(points);
}

}  // namespace pointjet
