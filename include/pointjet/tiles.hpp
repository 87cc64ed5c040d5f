// Clouds bigger than memory: the presets over spatial tiles with halos (docs/tiles.md).
//
// The cloud is read as a stream (PointReader), split into square tiles in x-y (full
// height), and each tile is filtered together with a halo wide enough that its own points
// get exactly the in-core result: the scales, the working frame and the neighbourhood
// size are measured once, on a sample of the whole cloud, and given to every tile
// (PresetParams::fixed). Only each tile's own points go to the PointWriter.
#pragma once
#include <pointjet/backend.hpp>
#include <pointjet/cloud.hpp>
#include <pointjet/pipeline.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pointjet {

// Positions read in chunks; never the whole cloud.
class PointReader {
 public:
  virtual ~PointReader() = default;
  virtual std::size_t size() const = 0;  // points in the stream
  virtual void rewind() = 0;             // back to the first point
  // Replaces `chunk` with the next at most `max` points; returns how many (0 at the end).
  virtual std::size_t read(Points& chunk, std::size_t max) = 0;
};

// Binary PLY (any vertex scalar types, no list properties in `vertex`), uncompressed LAS
// 1.0-1.4 (point formats 0-10, scale and offset applied) and XYZ text, by content (.laz
// is refused: LAZ is the Python package's); a registered reader (below) comes first.
std::unique_ptr<PointReader> open_point_reader(const std::string& path);
using PointReaderFactory = std::function<std::unique_ptr<PointReader>(const std::string& path)>;
// Files whose name ends with `extension` (".e57", case-insensitive) open with `factory`.
void register_point_reader(const std::string& extension, PointReaderFactory factory);

// An in-memory reader (tests, callers that hold the points).
std::unique_ptr<PointReader> points_reader(const Points& points);

// Receives each tile's own points: `index[m]` is the input index of out's point m.
class PointWriter {
 public:
  virtual ~PointWriter() = default;
  virtual void write(const std::vector<std::uint64_t>& index, const Cloud& out) = 0;
  virtual void commit() = 0;  // after the last tile
};

// Binary little-endian PLY of n points (x y z nx ny nz k1 k2 quality, double), each
// record written at its input index, so that the file holds the input order. Written to a
// temporary file beside `path`, renamed over it by commit() (atomic, as io.hpp's writers).
std::unique_ptr<PointWriter> ply_point_writer(const std::string& path, std::size_t n);

// A tile's own points as a part file (for workers on other machines: dask.py): records of
// the input index (uint64) and the 9 doubles above, little-endian, written atomically on
// commit(). merge_part hands a part's records to another writer (the final PLY) and
// returns how many it held.
std::unique_ptr<PointWriter> part_point_writer(const std::string& path);
std::size_t merge_part(const std::string& part, PointWriter& to,
                       std::size_t chunk_points = 1 << 20);

// The presets a tiled run can run. Enhance is left out: its 20 passes make the halo
// (below) cover most of any tile.
enum class TiledPreset { Denoise, Smooth, Jets };

// A preset and its parameters.
struct TiledParams {
  TiledPreset preset = TiledPreset::Denoise;
  PresetParams params;       // `fixed` is set by plan_tiles
  int passes = 1;            // smooth (SmoothParams::passes)
  bool filter_jets = false;  // jets (JetsParams::filter)
};

struct TileParams {
  // Tile edge in world units (x and y); 0 = auto: one tile when the cloud fits `memory`,
  // else the largest tiles whose points and halo fit it.
  double size = 0;
  // Bytes the run may use; 0 = half the machine's physical memory.
  std::size_t memory = 0;
  std::size_t sample_points = 200000;  // the scales' sample (a block of the cloud)
  std::size_t chunk_points = 1 << 20;  // points per read
  // Bytes per point of an in-core run, what the memory budget is divided by
  // (docs/benchmarks.md, peak memory: about 290 for denoise).
  double bytes_per_point = 400;
  // The neighbourhood radius is the sample's largest times this: the rest of the cloud
  // may be sparser than the sample, and the passes move the points (docs/tiles.md).
  double radius_margin = 1.5;
};

// What the tiled run chose and did.
struct TileReport {
  Report scales;  // the sample's run: the scales every tile used
  std::size_t sample_points = 0;
  double radius = 0;             // the neighbourhood radius the halo assumes, world units
  int hops = 0;                  // neighbourhood hops from a point's output back to its inputs
  double halo = 0;               // hops x radius, world units
  double tile_size = 0;          // world units
  std::size_t tiles = 0;         // tiles that held points
  std::size_t largest_tile = 0;  // points of the largest tile with its halo
  std::size_t points = 0;        // own points written
  std::size_t degenerate = 0, underflowed = 0, missed_rays = 0;  // summed over tiles
};

// The tile layout and the fixed scales: everything a worker needs to filter one tile
// (python/pointjet/dask.py runs one task per tile with it).
struct TilePlan {
  TiledParams preset;                         // with params.fixed set
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the cloud's bounding box
  double size = 0;  // tile edge; tile (ix, iy) starts at lo + size (ix, iy)
  int nx = 1, ny = 1;
  double halo = 0;
  TileReport report;
};

// Scans `reader` (bounding box, sample), measures the scales and plans the tiles.
TilePlan plan_tiles(PointReader& reader, const TiledParams& preset, const TileParams& tiles = {},
                    const BackendOptions& backend = {});
// Filters tile (ix, iy) of `plan`: reads its points and halo from `reader` and hands its
// own points to `writer` (not committed). Returns its counts.
TileReport filter_tile(PointReader& reader, PointWriter& writer, const TilePlan& plan, int ix,
                       int iy, const BackendOptions& backend = {},
                       std::size_t chunk_points = 1 << 20);
// plan_tiles, every tile, writer.commit().
TileReport filter_tiled(PointReader& reader, PointWriter& writer, const TiledParams& preset,
                        const TileParams& tiles = {}, const BackendOptions& backend = {});

// Half the machine's physical memory, in bytes (the default budget).
std::size_t default_memory_budget();

}  // namespace pointjet
