// Internal: the one mapping between named per-point columns (PLY vertex properties, PCD
// fields) and Cloud fields, used by every reader and writer of those formats.
#pragma once
#include "io/scalar_type.hpp"

#include <pointjet/cloud.hpp>
#include <pointjet/io.hpp>

#include <string>
#include <vector>

namespace pointjet::io_detail {

struct Column {
  std::string name;
  ScalarType type;
  std::vector<double> values;
};

// Moves x y z, nx ny nz (normal_x ...), k1 k2, quality, d1x d1y d1z into their Cloud
// fields and the rest into extras. Throws InputError naming `file` without x y z.
Cloud cloud_from_columns(std::vector<Column> columns, const std::string& file);

// A column to write: values at data[i * stride] for i < n.
struct ColumnView {
  std::string name;
  ScalarType type;
  const double* data;
  std::size_t stride;
};

// Checks that every field of the cloud has one entry per point (InputError otherwise)
// and lists the columns to write: x y z, nx ny nz, k1 k2, quality, d1x d1y d1z (when
// asked), then the extras whose names no field uses, with their own types.
std::vector<ColumnView> columns_for_writing(const Cloud& cloud, bool principal_directions,
                                            ScalarType field_type);

// Throws InputError when a field of the cloud has a size other than cloud.size().
void check_cloud_sizes(const Cloud& cloud);

// The precision option resolved for a format: double unless asked otherwise, or float
// where `auto_is_float`. Where a value of the cloud's fields is beyond the float range,
// `auto` gives double and `float` throws InputError.
ScalarType field_type(Precision p, bool auto_is_float, const Cloud& cloud);
ScalarType field_type(Precision p, bool auto_is_float, const Points& vertices);

}  // namespace pointjet::io_detail
