// Reading C3D motion-capture files (the public C3D file format specification,
// c3d.org: "The C3D File Format User Guide", Motion Lab Systems).
//
// A C3D file is a sequence of 512-byte blocks:
//   block 1            header (16-bit words: point count, analog values per
//                      frame, first/last frame, scale, data start, rate)
//   blocks p..p+n-1    parameter section: 4-byte preamble (byte 3 = processor
//                      type 84 Intel, 85 DEC, 86 MIPS), then groups (negative
//                      id) and parameters (positive id = their group), each
//                      with a signed name length (negative = locked) and an
//                      offset to the next entry
//   blocks d..         per frame: points x {X, Y, Z, residual word}, then
//                      analog samples-per-frame x channels, as int16 (scale
//                      > 0) or float (scale < 0)
//
//   c3d::File f = c3d::ReadC3d("walk.c3d");         // throws InputError
//   const c3d::Parameter* p = f.Find("POINT", "RATE");
//   Vec3 heel = f.Point(frame, f.PointIndex("LHEE")); // metres, NaN = gap
//
// Conventions: point coordinates are converted to metres (POINT:UNITS "mm"
// or "m"); a negative residual word marks an invalid point, which becomes
// NaN. Analog values are (raw - ANALOG:OFFSET) * ANALOG:SCALE *
// ANALOG:GEN_SCALE, in the units of ANALOG:UNITS. Events come from the EVENT
// group (TIMES are minutes and seconds; time_s = 60*min + s, on the same clock
// as FrameTime()). Errors are InputError naming the file, the byte offset and
// the parameter, e.g. "walk.c3d: byte 1034: parameter POINT:LABELS: data runs
// past the end of the parameter section (ends at byte 6144)".
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "datasets/session.h"

namespace ankletune::datasets::c3d {

enum class Processor { kIntel = 84, kDec = 85, kMips = 86 };
enum class DataType : int { kChar = -1, kByte = 1, kInt16 = 2, kFloat = 4 };

const char* ToString(Processor processor);

struct Parameter {
  std::string group;        // upper-case group name
  std::string name;         // upper-case parameter name
  std::string description;
  DataType type = DataType::kInt16;
  bool locked = false;
  std::vector<int> dimensions;  // as in the file, first index fastest
  size_t file_offset = 0;       // byte offset of the entry, for messages
  // Numeric data (byte, int16, float) in file order; int16 read signed.
  std::vector<double> numbers;
  // Character data: dimensions[0] is the string length, the remaining
  // dimensions count the strings; trailing blanks and NULs are trimmed.
  std::vector<std::string> strings;

  size_t element_count() const;
  // Signed 16-bit values reinterpreted as unsigned (counts above 32767).
  double AsUnsigned(size_t i) const;
};

struct Group {
  int id = 0;              // positive
  std::string name;
  std::string description;
  bool locked = false;
  std::vector<Parameter> parameters;
};

struct Header {
  int parameter_block = 2;        // 1-based block of the parameter section
  int point_count = 0;            // header word 2
  int analog_per_frame_total = 0; // header word 3: channels x samples
  int first_frame = 1;            // header word 4 (1-based)
  int last_frame = 0;             // header word 5
  int max_interpolation_gap = 0;
  float scale = 1.0f;             // negative: float storage
  int data_block = 0;             // 1-based block of the 3-D data
  int analog_samples_per_frame = 0;
  float frame_rate_hz = 0.0f;
};

struct Event {
  std::string label;    // e.g. "Foot Strike", "Foot Off"
  std::string context;  // e.g. "Left", "Right", "General"
  double time_s = 0.0;
};

struct File {
  std::string path;  // as given, for messages
  Header header;
  Processor processor = Processor::kIntel;
  bool float_storage = false;
  std::vector<Group> groups;

  double point_rate_hz = 0.0;
  size_t first_frame = 1;      // 1-based frame number of the first frame
  size_t frame_count = 0;
  std::vector<std::string> point_labels;
  std::vector<Vec3> points;            // [frame * point_labels.size() + p], m
  std::vector<float> residuals;        // same layout; -1 where invalid

  double analog_rate_hz = 0.0;
  size_t analog_samples_per_frame = 0;
  std::vector<std::string> analog_labels;
  std::vector<std::string> analog_units;
  std::vector<double> analog;          // [sample * channels + channel]

  std::vector<Event> events;

  size_t point_count() const { return point_labels.size(); }
  size_t analog_channel_count() const { return analog_labels.size(); }
  size_t analog_sample_count() const { return frame_count * analog_samples_per_frame; }

  const Group* FindGroup(std::string_view group) const;
  // Case-insensitive lookup; nullptr if absent.
  const Parameter* Find(std::string_view group, std::string_view name) const;
  // Index of a point label (exact match after trimming), else of the one
  // label whose Nexus "Subject:" prefix removed matches ("Pat01:LASI" for
  // "LASI"); -1 if absent or if several subjects carry the name.
  int PointIndex(std::string_view label) const;
  int AnalogIndex(std::string_view label) const;
  const Vec3& Point(size_t frame, size_t point) const {
    return points[frame * point_labels.size() + point];
  }
  double Analog(size_t sample, size_t channel) const {
    return analog[sample * analog_labels.size() + channel];
  }
  // Time of 0-based frame i on the clock of the EVENT group: frame number
  // (first_frame + i) is at (first_frame + i - 1) / rate.
  double FrameTime(size_t i) const {
    return static_cast<double>(first_frame - 1 + i) / point_rate_hz;
  }
};

// Reads and parses a whole file. Throws InputError (see above).
File ReadC3d(const std::filesystem::path& path);
// Parses bytes already in memory; `name` is used in messages.
File ParseC3d(std::string_view bytes, const std::string& name);

}  // namespace ankletune::datasets::c3d
