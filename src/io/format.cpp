// The public entry points of io.hpp: format names, detection, and dispatch to the
// per-format readers and writers.
#include "io/cloud_columns.hpp"
#include "io/formats.hpp"
#include "io/text_scan.hpp"

#include <pointjet/errors.hpp>
#include <pointjet/io.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace pointjet {

using namespace io_detail;

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

// The whole file in memory: the readers work on buffers (and report byte offsets).
std::string io_detail::slurp(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status))
    throw InputError(path + ": is a directory, not a file");
  // A device (/dev/zero, a terminal) has no end: only files and pipes are read.
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
      !std::filesystem::is_fifo(status))
    throw InputError(path +
                     ": not a regular file (a device or a socket): cannot read a cloud from it");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading: " + std::strerror(errno));
  std::string data;
  const std::uintmax_t size =
      std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
  if (!ec && size > 0) {
    data.resize(static_cast<std::size_t>(size));
    in.read(data.data(), static_cast<std::streamsize>(size));
    data.resize(static_cast<std::size_t>(in.gcount()));
    in.clear();
  }
  // Whatever is left (a file that grew, or a pipe whose size is unknown).
  data.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path + ": read error");
  return data;
}

namespace {

FileFormat resolve(FileFormat f, std::string_view data, const std::string& path) {
  if (f != FileFormat::Auto) return f;
  FileFormat d = detect_file_format(data.substr(0, 4096));
  if (d != FileFormat::Auto) return d;
  return file_format_from_path(path);
}

FileFormat resolve_for_writing(FileFormat f, const std::string& path) {
  return f == FileFormat::Auto ? file_format_from_path(path) : f;
}

}  // namespace

FileFormat file_format_from_string(std::string_view s) {
  const std::string l = lower(s);
  if (l == "auto") return FileFormat::Auto;
  if (l == "ply") return FileFormat::Ply;
  if (l == "xyz") return FileFormat::Xyz;
  if (l == "off") return FileFormat::Off;
  if (l == "pcd") return FileFormat::Pcd;
  if (l == "las") return FileFormat::Las;
  if (l == "laz") fail_laz("format \"laz\"");
  throw InputError("unknown file format " + quote_token(s) +
                   " (expected ply, xyz, off, pcd or las)");
}

const char* to_string(FileFormat f) {
  switch (f) {
    case FileFormat::Auto:
      return "auto";
    case FileFormat::Ply:
      return "ply";
    case FileFormat::Xyz:
      return "xyz";
    case FileFormat::Off:
      return "off";
    case FileFormat::Pcd:
      return "pcd";
    case FileFormat::Las:
      return "las";
  }
  return "?";
}

FileFormat file_format_from_path(const std::string& path) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".ply") return FileFormat::Ply;
  if (ext == ".xyz") return FileFormat::Xyz;
  if (ext == ".off") return FileFormat::Off;
  if (ext == ".pcd") return FileFormat::Pcd;
  if (ext == ".las") return FileFormat::Las;
  if (ext == ".laz") fail_laz(path);
  throw InputError(path + ": unknown file format (extension " + quote_token(ext) +
                   "; expected .ply, .xyz, .off, .pcd or .las)");
}

FileFormat detect_file_format(std::string_view head) {
  if (head.substr(0, 4) == "LASF") return FileFormat::Las;
  LineCursor lines(head);
  std::string_view line;
  if (!lines.next(line)) return FileFormat::Auto;
  const std::string_view first = trim(line);
  if (first == "ply") return FileFormat::Ply;
  Tokens tok(first);
  std::string_view word;
  if (tok.next(word) && (word == "OFF" || word == "NOFF" || word == "COFF" || word == "CNOFF"))
    return FileFormat::Off;
  // PCD: comment lines, then VERSION or FIELDS.
  LineCursor pcd(head);
  while (pcd.next(line)) {
    std::string_view t = trim(line);
    if (t.empty()) continue;
    if (t.front() == '#') {
      if (t.find(".PCD") != std::string_view::npos) return FileFormat::Pcd;
      continue;
    }
    if (t.substr(0, 8) == "VERSION " || t.substr(0, 7) == "FIELDS ") return FileFormat::Pcd;
    // XYZ: the first content line is all numbers.
    Tokens nums(t);
    std::size_t n = 0;
    double v;
    while (nums.next(word)) {
      if (!parse_double(word, v)) return FileFormat::Auto;
      ++n;
    }
    return n == 3 || n == 6 ? FileFormat::Xyz : FileFormat::Auto;
  }
  return FileFormat::Auto;
}

namespace {
Cloud read_cloud_any(std::string_view data, FileFormat format, const std::string& name);
}  // namespace

// A point with a finite position has a finite normal: the filters and `info` trust both.
// (A NaN point, as organised PCD clouds hold, may have NaN normals: it is dropped whole.)
Cloud read_cloud_from_buffer(std::string_view data, FileFormat format, const std::string& name) {
  Cloud c = read_cloud_any(data, format, name);
  for (std::size_t i = 0; i < c.normals.size(); ++i)
    if (c.positions[i].allFinite() && !c.normals[i].allFinite())
      throw InputError(name + ": point " + std::to_string(i) + " has a NaN or infinite normal");
  return c;
}

namespace {
Cloud read_cloud_any(std::string_view data, FileFormat format, const std::string& name) {
  switch (format) {
    case FileFormat::Ply:
      return read_ply(data, name, false).cloud;
    case FileFormat::Xyz:
      return read_xyz(data, name);
    case FileFormat::Off: {
      Cloud c;
      c.positions = read_off(data, name, &c.normals).vertices;
      return c;
    }
    case FileFormat::Pcd:
      return read_pcd(data, name);
    case FileFormat::Las:
      return read_las(data, name);
    case FileFormat::Auto: {
      FileFormat d = detect_file_format(data.substr(0, 4096));
      if (d == FileFormat::Auto)
        throw InputError(name + ": unknown file format (not PLY, OFF, PCD, LAS or XYZ)");
      return read_cloud_from_buffer(data, d, name);
    }
  }
  throw InputError(name + ": unknown file format");
}
}  // namespace

Cloud read_cloud(const std::string& path, FileFormat format) {
  const std::string data = slurp(path);
  return read_cloud_from_buffer(data, resolve(format, data, path), path);
}

Cloud read_cloud(std::istream& in, FileFormat format, const std::string& name) {
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(name + ": read error");
  return read_cloud_from_buffer(data, format, name);
}

Mesh read_mesh_from_buffer(std::string_view data, FileFormat format, const std::string& name) {
  switch (format) {
    case FileFormat::Ply: {
      PlyContents c = read_ply(data, name, true);
      return Mesh{std::move(c.cloud.positions), std::move(c.faces)};
    }
    case FileFormat::Off:
      return read_off(data, name);
    case FileFormat::Auto: {
      FileFormat d = detect_file_format(data.substr(0, 4096));
      if (d == FileFormat::Auto) throw InputError(name + ": unknown file format (not PLY or OFF)");
      return read_mesh_from_buffer(data, d, name);
    }
    default:
      throw InputError(name + ": a mesh must be an OFF or PLY file, not " + to_string(format));
  }
}

Mesh read_mesh(const std::string& path, FileFormat format) {
  const std::string data = slurp(path);
  return read_mesh_from_buffer(data, resolve(format, data, path), path);
}

void write_cloud(const Cloud& cloud, std::ostream& out, const WriteOptions& options) {
  switch (options.format) {
    case FileFormat::Ply:
      return write_ply(cloud, out, options);
    case FileFormat::Xyz:
      return write_xyz(cloud, out, options);
    case FileFormat::Off:
      check_cloud_sizes(cloud);
      return write_off(cloud.positions, {}, out, options);
    case FileFormat::Pcd:
      return write_pcd(cloud, out, options);
    case FileFormat::Las:
      return write_las(cloud, out, options);
    case FileFormat::Auto:
      break;
  }
  throw InputError("write_cloud to a stream needs an explicit format");
}

void write_cloud(const Cloud& cloud, const std::string& path, const WriteOptions& options) {
  WriteOptions o = options;
  o.format = resolve_for_writing(options.format, path);
  check_cloud_sizes(cloud);  // before creating any file
  write_file_atomically(
      path, [&](std::ostream& out) { write_cloud(cloud, out, o); }, options.protected_paths);
}

void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options) {
  WriteOptions o = options;
  o.format = resolve_for_writing(options.format, path);
  check_face_indices(mesh.faces, mesh.vertices.size(), path);
  if (o.format == FileFormat::Off) {
    write_file_atomically(
        path, [&](std::ostream& out) { write_off(mesh.vertices, mesh.faces, out, o); },
        options.protected_paths);
  } else if (o.format == FileFormat::Ply) {
    Cloud c;
    c.positions = mesh.vertices;
    write_file_atomically(
        path, [&](std::ostream& out) { write_ply(c, out, o, &mesh.faces); },
        options.protected_paths);
  } else {
    throw InputError(path + ": a mesh can be written as OFF or PLY, not " + to_string(o.format));
  }
}

}  // namespace pointjet
