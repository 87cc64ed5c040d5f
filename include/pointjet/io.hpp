// Reading and writing point clouds and meshes: PLY, XYZ, OFF, PCD, LAS; Stanford scan merging.
//
// Every reader throws pointjet::InputError on malformed input with a message that names
// the file, the line (text) or byte offset (binary) and what was wrong. Readers accept
// NaN/Inf coordinates: validating them is the caller's job. Every writer is atomic: it
// writes a temporary file in the destination folder, fsyncs it and renames it over the
// destination, so a reader never sees a half-written file and a failure leaves the old
// file (if any) as it was.
#pragma once
#include <pointjet/cloud.hpp>
#include <pointjet/types.hpp>

#include <Eigen/Geometry>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace pointjet {

enum class FileFormat { Auto, Ply, Xyz, Off, Pcd, Las };

// "ply", "xyz", "off", "pcd", "las" (and "auto"); throws InputError on anything else
// ("laz" with a message that LAZ is the Python package's).
FileFormat file_format_from_string(std::string_view s);
const char* to_string(FileFormat f);

// By extension (.ply .xyz .off .pcd .las, case-insensitive); throws InputError naming the
// path when the extension is unknown, or is .laz: compressed LAS is read and written by the
// Python package (laspy + lazrs), not by the library.
FileFormat file_format_from_path(const std::string& path);

// By content: "ply" magic, "OFF"/"NOFF"/"COFF" magic, "LASF", a PCD header; XYZ otherwise when
// the first line holds numbers; Auto when nothing fits.
FileFormat detect_file_format(std::string_view head);

// --- reading -------------------------------------------------------------------------
// Known PLY/PCD vertex properties map to Cloud fields: x y z; nx ny nz (also normal_x
// normal_y normal_z); k1 k2; quality; d1x d1y d1z. A group that is incomplete (say nx
// and ny without nz) and every other scalar vertex property goes to Cloud::extras.
// List properties of the vertex element are read past (Cloud has no place for them), as
// are elements other than `vertex` (and `face` for meshes). ASCII PLY holds one record per
// line, as every writer does; a record split over lines is reported as malformed.
// The format is detected from the content (then the extension) unless given.
// LAS (1.0-1.4, point formats 0-10): x y z = the stored integers x scale + offset, in
// double; every standard dimension becomes an extra named as laspy names it (intensity,
// return_number, number_of_returns, classification, synthetic, key_point, withheld,
// overlap, scanner_channel, scan_direction_flag, edge_of_flight_line, scan_angle_rank or
// scan_angle, user_data, point_source_id, gps_time, red green blue, nir, wavepacket_index
// wavepacket_offset wavepacket_size return_point_wave_location x_t y_t z_t), every
// extra-bytes dimension an extra of its own name (NormalX/Y/Z the normals; scaled ones as
// double), and the header with its VLRs goes to Cloud::las. LAZ is an InputError.
Cloud read_cloud(const std::string& path, FileFormat format = FileFormat::Auto);
// From memory or a stream (fuzzers, pipes); `name` is used in error messages.
Cloud read_cloud_from_buffer(std::string_view data, FileFormat format,
                             const std::string& name = "<buffer>");
Cloud read_cloud(std::istream& in, FileFormat format, const std::string& name = "<stream>");

// A triangle mesh from OFF or PLY (element `face`, list `vertex_indices` or
// `vertex_index`). Polygons are split into triangle fans; every index is range-checked.
Mesh read_mesh(const std::string& path, FileFormat format = FileFormat::Auto);
Mesh read_mesh_from_buffer(std::string_view data, FileFormat format,
                           const std::string& name = "<buffer>");

// --- writing -------------------------------------------------------------------------
enum class PlyEncoding { BinaryLittleEndian, BinaryBigEndian, Ascii };
enum class PcdEncoding { Binary, Ascii };
// The scalar type written for positions, normals, curvatures, quality, directions.
// Auto: double for PLY (no loss), float for PCD (what PCL's point types hold); text
// formats write the shortest decimal that reads back to the same double (or float).
enum class Precision { Auto, Float, Double };

struct WriteOptions {
  FileFormat format = FileFormat::Auto;  // Auto: from the output path's extension
  PlyEncoding ply_encoding = PlyEncoding::BinaryLittleEndian;
  PcdEncoding pcd_encoding = PcdEncoding::Binary;
  Precision precision = Precision::Auto;
  bool principal_directions = false;  // PLY/PCD: also write d1x d1y d1z when present
  // Paths that must not be overwritten (the inputs): writing to one of them, or to any
  // other name of the same file (hard link, symlink), throws InputError.
  std::vector<std::string> protected_paths;
};

// PLY/PCD write every field the cloud has (nx ny nz, k1 k2, quality, d1 on request) and
// every extra property with its own type; a field replaces an extra of the same name.
// XYZ writes x y z, plus nx ny nz when the cloud has normals. OFF writes the vertices.
// LAS writes the extras named as the LAS reader names them into the point record and the
// rest as extra bytes: normals as NormalX NormalY NormalZ, with curvatures Curvature =
// (k1 + k2) / 2, k1, k2, then quality (float unless precision says double). The version,
// point format, scale, offset and VLRs are the cloud's LAS header's where it has one
// (a format that lacks a dimension present is widened); otherwise LAS 1.4, the smallest
// of formats 6-10 that holds the dimensions, and a grid chosen from the bounds (docs/cli.md).
void write_cloud(const Cloud& cloud, const std::string& path, const WriteOptions& options = {});
// To a stream; options.format must not be Auto.
void write_cloud(const Cloud& cloud, std::ostream& out, const WriteOptions& options);

// OFF or PLY (face element with `vertex_indices`).
void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options = {});

// Atomic file replacement: `write` fills a stream that goes to a temporary file next to
// `path`; on success the file is flushed, fsynced and renamed to `path`. When `write`
// throws, the temporary file is removed and the exception propagates. Throws InputError
// when `path` names the same file as one of `protected_paths`, or cannot be written.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           const std::vector<std::string>& protected_paths = {});

// True when both paths exist and name the same file (same device and inode).
bool same_file(const std::string& a, const std::string& b);

// --- Stanford 3D Scanning Repository ---------------------------------------------------
// One `bmesh FILE tx ty tz qx qy qz qw` line of a .conf file (`camera` lines are ignored).
struct StanfordScan {
  std::string file;  // as written in the .conf (relative to its folder)
  Vec3 translation;
  Eigen::Quaterniond rotation;  // normalised
};
std::vector<StanfordScan> read_stanford_conf(const std::string& conf_path);
std::vector<StanfordScan> read_stanford_conf_from_buffer(std::string_view data,
                                                         const std::string& name = "<buffer>");

// The pose of a scan maps its points into the common frame: p' = R^T p + t, where R is
// the usual rotation matrix of the quaternion (qx qy qz qw) as written in the file (Eigen's
// toRotationMatrix()). Scanalyze stores the matrix for OpenGL's column-major layout, hence
// the transpose. Verified on the bunny: the merged scans lie at a median 6.4e-5 from
// bun_zipper.ply this way, 2.5e-2 with p' = R p + t (tests/io/test_stanford_merge.cpp).
Vec3 apply_pose(const StanfordScan& scan, const Vec3& p);
// The rotation part of the pose (R^T above), for normals and directions.
Mat3 pose_rotation(const StanfordScan& scan);

// Reads every scan of the .conf (paths relative to the .conf's folder), applies its pose
// to positions (and rotates normals if any) and concatenates them in .conf order.
// Extra properties are kept only when every scan has them.
Cloud merge_stanford_conf(const std::string& conf_path);

}  // namespace pointjet
