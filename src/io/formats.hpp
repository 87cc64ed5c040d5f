// Internal: one reader and one writer per format, on memory buffers and streams. The
// public functions of io.hpp pick among these (format.cpp).
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/io.hpp>
#include <pointjet/types.hpp>

#include <iosfwd>
#include <string>
#include <string_view>

namespace pointjet::io_detail {

// PLY: `want_faces` also reads the face element (for meshes); a cloud ignores it.
struct PlyContents {
  Cloud cloud;
  std::vector<std::array<Index, 3>> faces;
};
PlyContents read_ply(std::string_view data, const std::string& file, bool want_faces);
void write_ply(const Cloud& cloud, std::ostream& out, const WriteOptions& options,
               const std::vector<std::array<Index, 3>>* faces = nullptr);

Cloud read_xyz(std::string_view data, const std::string& file);
void write_xyz(const Cloud& cloud, std::ostream& out, const WriteOptions& options);

// OFF (also NOFF with normals, COFF whose colours are skipped).
Mesh read_off(std::string_view data, const std::string& file, Points* normals = nullptr);
void write_off(const Points& vertices, const std::vector<std::array<Index, 3>>& faces,
               std::ostream& out, const WriteOptions& options);

Cloud read_pcd(std::string_view data, const std::string& file);
void write_pcd(const Cloud& cloud, std::ostream& out, const WriteOptions& options);

// LAS 1.0-1.4, point formats 0-10 (las_read.cpp, las_write.cpp).
Cloud read_las(std::string_view data, const std::string& file);
void write_las(const Cloud& cloud, std::ostream& out, const WriteOptions& options);
// The InputError for LAZ: compressed LAS is the Python package's (laspy + lazrs).
[[noreturn]] void fail_laz(const std::string& file);

// Throws InputError naming `file` when a face index is outside [0, vertex_count).
void check_face_indices(const std::vector<std::array<Index, 3>>& faces, std::size_t vertex_count,
                        const std::string& file);

// Writes `bytes` to the stream, throwing InputError when the stream fails.
void put(std::ostream& out, const std::string& bytes);

// The whole file at `path` in memory (a file or a pipe; a directory or a device is an
// InputError).
std::string slurp(const std::string& path);

}  // namespace pointjet::io_detail
