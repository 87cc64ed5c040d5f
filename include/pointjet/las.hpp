// What a LAS file holds besides its points' dimensions. A cloud read from LAS keeps it
// (Cloud::las) so that writing LAS again keeps the version, the point format, the scale
// and offset (while the points fit them) and the VLRs (the coordinate system among them).
#pragma once
#include <pointjet/types.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace pointjet {

// A variable-length record (in the header block) or an extended one (after the points,
// LAS 1.3 waveform data and LAS 1.4 EVLRs), carried as bytes.
struct LasVlr {
  std::string user_id;  // at most 16 bytes ("LASF_Projection", "LASF_Spec", ...)
  std::uint16_t record_id = 0;
  std::string description;  // at most 32 bytes
  std::string data;         // the payload
  bool extended = false;    // an EVLR
};

struct LasHeader {
  int version_minor = 4;  // LAS 1.<version_minor>, 0 to 4
  int point_format = 6;   // point data record format, 0 to 10
  Vec3 scale = Vec3::Constant(0.001);
  Vec3 offset = Vec3::Zero();
  std::uint16_t file_source_id = 0;
  std::uint16_t global_encoding = 0;
  std::array<std::uint8_t, 16> guid{};  // the project id, as its 16 bytes
  std::string system_identifier;
  std::uint16_t creation_day = 0, creation_year = 0;
  // Every VLR and EVLR of the file, in order, the extra-bytes descriptors (LASF_Spec 4)
  // included: a writer describes the cloud's extras anew, reusing their types, scales
  // and offsets by name where the values still fit them.
  std::vector<LasVlr> vlrs;
};

}  // namespace pointjet
