// Tests of datasets/c3d_reader on tiny files written byte by byte by the
// test-side writer (every processor format, int and float storage), on
// malformed files (each error names the byte offset and the parameter), and
// on the real recordings in ../shared/realdata.
#include "datasets/c3d_reader.h"

#include <gtest/gtest.h>

#include <limits>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "datasets/input_error.h"
#include "tests/datasets/c3d_test_writer.h"
#include "tests/realdata.h"

namespace ankletune::datasets::c3d {
namespace {

using testing::C3dProc;
using testing::C3dSpec;
using testing::Chars;
using testing::Num;

constexpr double kIntTolerance = 1e-12;     // int16 x scale is exact in double
constexpr double kFloatTolerance = 1e-6;    // float32 round trip, relative

// 2 markers, 3 frames, 2 analog channels x 2 samples per frame.
// Marker B is invalid (negative residual) in frame 1.
C3dSpec SmallSpec(C3dProc proc, bool float_storage) {
  C3dSpec s;
  s.proc = proc;
  s.float_storage = float_storage;
  s.point_scale = 0.5f;
  s.rate_hz = 50.0f;
  s.first_frame = 11;
  s.points = 2;
  s.analog_channels = 2;
  s.analog_per_frame = 2;
  s.groups = {{1, "POINT", "3-D points"}, {2, "ANALOG", "analog"}, {3, "EVENT", "events"},
              {4, "SUBJECTS", ""}};
  s.params.push_back(Num(1, "USED", 2, {}, {2}));
  s.params.push_back(Num(1, "SCALE", 4, {}, {float_storage ? -0.5 : 0.5}));
  s.params.push_back(Num(1, "RATE", 4, {}, {50.0}));
  s.params.push_back(Num(1, "DATA_START", 2, {}, {5}));
  auto units = Chars(1, "UNITS", 2, {"mm"});
  units.dims = {2};
  s.params.push_back(units);
  auto labels = Chars(1, "LABELS", 4, {"A", "B"});
  labels.locked = true;
  labels.description = "marker names";
  s.params.push_back(labels);
  s.params.push_back(Num(2, "USED", 2, {}, {2}));
  s.params.push_back(Chars(2, "LABELS", 3, {"F1", "EMG"}));
  s.params.push_back(Num(2, "SCALE", 4, {2}, {0.25, -2.0}));
  s.params.push_back(Num(2, "OFFSET", 2, {2}, {10, -4}));
  s.params.push_back(Num(2, "GEN_SCALE", 4, {}, {2.0}));
  s.params.push_back(Num(2, "RATE", 4, {}, {100.0}));
  s.params.push_back(Num(3, "USED", 2, {}, {2}));
  s.params.push_back(Chars(3, "LABELS", 11, {"Foot Off", "Foot Strike"}));
  s.params.push_back(Chars(3, "CONTEXTS", 5, {"Right", "Left"}));
  s.params.push_back(Num(3, "TIMES", 4, {2, 2}, {0.0, 0.34, 1.0, 0.22}));
  s.params.push_back(Num(4, "NAMES", -1, {3, 2, 2}, {}));
  s.params.back().strings = {"ab", "cde", "f", "ghi"};
  for (int f = 0; f < 3; ++f) {
    // Integer storage holds counts (x scale = mm); float storage holds mm.
    const double k = float_storage ? 0.5 : 1.0;
    std::vector<double> row = {k * (100 + f), k * (-200 - f), k * 30, 3,   // A, residual 3
                               k * (7 * f), k * 40, k * (-5), f == 1 ? -1.0 : 2};
    // analog: sample 0 (ch0, ch1), sample 1 (ch0, ch1), raw counts.
    row.insert(row.end(), {10.0 + f, -4.0, 14.0 + f, 0.0 + f});
    s.frames.push_back(row);
  }
  return s;
}

class C3dFormats : public ::testing::TestWithParam<std::tuple<C3dProc, bool>> {};

TEST_P(C3dFormats, ReadsPointsAnalogEventsAndParameters) {
  const auto [proc, float_storage] = GetParam();
  const std::string bytes = SmallSpec(proc, float_storage).Build();
  const File f = ParseC3d(bytes, "tiny.c3d");
  EXPECT_EQ(static_cast<int>(f.processor), static_cast<int>(proc));
  EXPECT_EQ(f.float_storage, float_storage);
  EXPECT_DOUBLE_EQ(f.point_rate_hz, 50.0);
  EXPECT_EQ(f.first_frame, 11u);
  ASSERT_EQ(f.frame_count, 3u);
  ASSERT_EQ(f.point_count(), 2u);
  EXPECT_EQ(f.point_labels[0], "A");
  EXPECT_EQ(f.point_labels[1], "B");
  const double tol = float_storage ? kFloatTolerance : kIntTolerance;
  for (size_t fr = 0; fr < 3; ++fr) {
    const double i = static_cast<double>(fr);
    // Integer storage: count x 0.5 mm; float: the mm value directly. Both
    // are (100 + f) / 2 mm = metres / 1000.
    EXPECT_NEAR(f.Point(fr, 0).x, 0.5 * (100 + i) * 1e-3, tol);
    EXPECT_NEAR(f.Point(fr, 0).y, 0.5 * (-200 - i) * 1e-3, tol);
    EXPECT_NEAR(f.Point(fr, 0).z, 0.5 * 30 * 1e-3, tol);
    EXPECT_NEAR(f.residuals[fr * 2], 3 * 0.5, tol);
    if (fr == 1) {
      EXPECT_TRUE(std::isnan(f.Point(fr, 1).x));
      EXPECT_TRUE(std::isnan(f.Point(fr, 1).z));
      EXPECT_LT(f.residuals[fr * 2 + 1], 0.0f);
    } else {
      EXPECT_NEAR(f.Point(fr, 1).x, 0.5 * 7 * i * 1e-3, tol);
      EXPECT_NEAR(f.Point(fr, 1).z, -0.5 * 5 * 1e-3, tol);
    }
  }
  ASSERT_EQ(f.analog_channel_count(), 2u);
  ASSERT_EQ(f.analog_samples_per_frame, 2u);
  EXPECT_DOUBLE_EQ(f.analog_rate_hz, 100.0);
  EXPECT_EQ(f.analog_labels[1], "EMG");
  for (size_t fr = 0; fr < 3; ++fr) {
    const double i = static_cast<double>(fr);
    // (raw - offset) x scale x gen_scale
    EXPECT_NEAR(f.Analog(2 * fr, 0), (10 + i - 10) * 0.25 * 2.0, kFloatTolerance);
    EXPECT_NEAR(f.Analog(2 * fr, 1), (-4 + 4) * -2.0 * 2.0, kFloatTolerance);
    EXPECT_NEAR(f.Analog(2 * fr + 1, 0), (14 + i - 10) * 0.25 * 2.0, kFloatTolerance);
    EXPECT_NEAR(f.Analog(2 * fr + 1, 1), (i + 4) * -2.0 * 2.0, kFloatTolerance);
  }
  ASSERT_EQ(f.events.size(), 2u);
  // Sorted by time: 0:00.34 (Right Foot Off) then 1:00.22 (Left Foot Strike).
  EXPECT_EQ(f.events[0].label, "Foot Off");
  EXPECT_EQ(f.events[0].context, "Right");
  EXPECT_NEAR(f.events[0].time_s, 0.34, kFloatTolerance);
  EXPECT_EQ(f.events[1].context, "Left");
  EXPECT_NEAR(f.events[1].time_s, 60.22, 1e-5);
  // Frame clock: frame number 11 at 10 / 50 Hz.
  EXPECT_DOUBLE_EQ(f.FrameTime(0), 0.2);

  const Parameter* labels = f.Find("point", "labels");
  ASSERT_NE(labels, nullptr);
  EXPECT_TRUE(labels->locked);
  EXPECT_EQ(labels->description, "marker names");
  EXPECT_FALSE(f.Find("POINT", "RATE")->locked);
  const Group* g = f.FindGroup("ANALOG");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->id, 2);
  EXPECT_EQ(g->description, "analog");
  // A 3-D character array (3, 2, 2): four strings of three characters.
  const Parameter* names = f.Find("SUBJECTS", "NAMES");
  ASSERT_NE(names, nullptr);
  ASSERT_EQ(names->strings.size(), 4u);
  EXPECT_EQ(names->strings[1], "cde");
  EXPECT_EQ(names->strings[2], "f");
  EXPECT_EQ(names->dimensions, (std::vector<int>{3, 2, 2}));
  EXPECT_NEAR(f.Find("ANALOG", "SCALE")->numbers[1], -2.0, kFloatTolerance);
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, C3dFormats,
    ::testing::Combine(::testing::Values(C3dProc::kIntel, C3dProc::kDec, C3dProc::kMips),
                       ::testing::Bool()));

TEST(C3dDecFloat, DecodesKnownBitPatterns) {
  // VAX F_floating 1.0 is 0x4080 0x0000 (exponent 129, fraction 0): the words
  // as stored by DEC are 80 40 00 00. -0.75 is 0xC040 0x0000.
  C3dSpec s = SmallSpec(C3dProc::kDec, true);
  std::string bytes = s.Build();
  // Header words 11-12 hold the frame rate; overwrite with 1.0 and check the
  // POINT:RATE fallback is not used by removing nothing: read header only.
  bytes[20] = static_cast<char>(0x80);
  bytes[21] = static_cast<char>(0x40);
  bytes[22] = 0;
  bytes[23] = 0;
  const File f = ParseC3d(bytes, "dec.c3d");
  EXPECT_FLOAT_EQ(f.header.frame_rate_hz, 1.0f);
  bytes[20] = 0x40;
  bytes[21] = static_cast<char>(0xC0);
  EXPECT_FLOAT_EQ(ParseC3d(bytes, "dec.c3d").header.frame_rate_hz, -0.75f);
}

TEST(C3dLabels, SplitLabelsUnsignedAnalogAndBytes) {
  C3dSpec s = SmallSpec(C3dProc::kIntel, false);
  // Labels split over LABELS and LABELS2 (files with more than 255 points).
  for (auto& p : s.params) {
    if (p.group_id == 1 && p.name == "LABELS") p.strings = {"A"};
    if (p.group_id == 1 && p.name == "LABELS") p.dims = {4, 1};
  }
  s.params.push_back(Chars(1, "LABELS2", 4, {"B"}));
  // ANALOG:FORMAT UNSIGNED: raw words are 0..65535 (offset 32768 typical).
  s.params.push_back(Chars(2, "FORMAT", 8, {"UNSIGNED"}));
  s.params.push_back(Num(4, "FLAGS", 1, {3}, {1, -2, 7}));
  for (auto& p : s.params) {
    if (p.group_id == 2 && p.name == "OFFSET") p.numbers = {-32768, 0};  // 32768 unsigned
  }
  s.frames[0][8] = -32768 + 100;  // ch0 sample 0 raw word 0x8064 = 32868 unsigned
  const File f = ParseC3d(s.Build(), "split.c3d");
  ASSERT_EQ(f.point_labels.size(), 2u);
  EXPECT_EQ(f.point_labels[1], "B");
  EXPECT_NEAR(f.Analog(0, 0), (32868.0 - 32768.0) * 0.25 * 2.0, kFloatTolerance);
  const Parameter* flags = f.Find("SUBJECTS", "FLAGS");
  ASSERT_NE(flags, nullptr);
  EXPECT_EQ(flags->type, DataType::kByte);
  EXPECT_EQ(flags->numbers, (std::vector<double>{1, -2, 7}));
}

std::string ErrorOf(const std::string& bytes) {
  try {
    ParseC3d(bytes, "bad.c3d");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(C3dErrors, TruncatedDataNamesBytes) {
  std::string bytes = SmallSpec(C3dProc::kIntel, true).Build();
  bytes.resize(4 * 512 + 20);
  const std::string e = ErrorOf(bytes);
  EXPECT_NE(e.find("bad.c3d: byte"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(e.find("3 frames"), std::string::npos) << e;
}

// Issue 20: an analog sample has no "invalid" mark as a point has, so a
// non-finite one (float storage) is refused naming channel and frame.
TEST(C3dErrors, NonFiniteAnalogSampleNamesChannelAndFrame) {
  C3dSpec s = SmallSpec(C3dProc::kIntel, true);
  s.frames[1][9] = std::numeric_limits<double>::infinity();  // frame 12, sample 0, ch1 'EMG'
  const std::string e = ErrorOf(s.Build());
  EXPECT_NE(e.find("bad.c3d: byte"), std::string::npos) << e;
  EXPECT_NE(e.find("analog channel 2 'EMG', frame 12: inf is not finite"), std::string::npos) << e;
  // A non-finite point is a gap, as the format allows.
  C3dSpec gap = SmallSpec(C3dProc::kIntel, true);
  gap.frames[1][0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ErrorOf(gap.Build()), "");
}

TEST(C3dErrors, TruncatedHeader) {
  EXPECT_NE(ErrorOf(std::string(100, '\0')).find("truncated"), std::string::npos);
}

TEST(C3dErrors, UnknownProcessor) {
  C3dSpec s = SmallSpec(C3dProc::kIntel, false);
  s.processor_byte_override = 90;
  const std::string e = ErrorOf(s.Build());
  EXPECT_NE(e.find("byte 515"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown processor type 90"), std::string::npos) << e;
}

TEST(C3dErrors, ParameterPastTheEnd) {
  C3dSpec s = SmallSpec(C3dProc::kIntel, false);
  // A float array of 250 x 250 values cannot fit in 3 parameter blocks.
  s.params.insert(s.params.begin() + 2, Num(1, "HUGE", 4, {250, 250}, {}));
  std::string bytes = s.Build();
  bytes.resize(4 * 512);  // the writer spilled it into the data blocks
  const std::string e = ErrorOf(bytes);
  EXPECT_NE(e.find("HUGE"), std::string::npos) << e;
  EXPECT_NE(e.find("past the end of the parameter section"), std::string::npos) << e;
  EXPECT_NE(e.find("byte "), std::string::npos) << e;
}

TEST(C3dErrors, MissingPointLabels) {
  C3dSpec s = SmallSpec(C3dProc::kMips, false);
  for (auto it = s.params.begin(); it != s.params.end(); ++it) {
    if (it->group_id == 1 && it->name == "LABELS") {
      s.params.erase(it);
      break;
    }
  }
  const std::string e = ErrorOf(s.Build());
  EXPECT_NE(e.find("POINT:LABELS"), std::string::npos) << e;
  EXPECT_NE(e.find("byte 512"), std::string::npos) << e;
}

TEST(C3dErrors, NotAC3dFile) {
  std::string bytes(1024, '\0');
  bytes[0] = 2;
  bytes[1] = 'X';
  EXPECT_NE(ErrorOf(bytes).find("not a C3D file"), std::string::npos);
}

// ReadC3d reads the file in one piece: the same File as parsing the bytes,
// and a missing file is an error naming it.
TEST(C3dFile, ReadFromDiskEqualsParsedBytesAndMissingFileIsNamed) {
  const std::string bytes = SmallSpec(C3dProc::kDec, false).Build();
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("ankletune_c3d_read_" + std::to_string(::getpid()) + ".c3d");
  {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  const File from_disk = ReadC3d(path);
  const File parsed = ParseC3d(bytes, path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(from_disk.points.size(), parsed.points.size());
  for (size_t i = 0; i < parsed.points.size(); ++i) {
    const bool valid = !std::isnan(parsed.points[i].x);
    EXPECT_EQ(!std::isnan(from_disk.points[i].x), valid) << i;
    if (valid) {
      EXPECT_EQ(from_disk.points[i].x, parsed.points[i].x) << i;
    }
  }
  ASSERT_EQ(from_disk.analog.size(), parsed.analog.size());
  for (size_t i = 0; i < parsed.analog.size(); ++i) EXPECT_EQ(from_disk.analog[i], parsed.analog[i]) << i;
  ASSERT_FALSE(parsed.analog.empty());

  const std::filesystem::path missing = path.string() + ".absent";
  try {
    ReadC3d(missing);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(missing.string()), std::string::npos) << what;
    EXPECT_NE(what.find("no such file"), std::string::npos) << what;
  }
}

std::filesystem::path RealFile(const char* name) {
  return std::filesystem::path(ANKLETUNE_REALDATA_DIR) / name;
}

TEST(C3dRealData, PlugInGaitOverground) {
  const auto path = RealFile("PiG_Motion3_FF.c3d");
  ANKLETUNE_REQUIRE_REALDATA(path);
  const File f = ReadC3d(path);
  EXPECT_EQ(f.processor, Processor::kIntel);
  EXPECT_TRUE(f.float_storage);
  EXPECT_DOUBLE_EQ(f.point_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(f.analog_rate_hz, 1000.0);
  EXPECT_EQ(f.point_count(), 97u);
  EXPECT_EQ(f.frame_count, static_cast<size_t>(f.header.last_frame - f.header.first_frame + 1));
  for (const char* m : {"LASI", "RASI", "LPSI", "RPSI", "LHEE", "RHEE", "LTOE", "RTOE"}) {
    EXPECT_GE(f.PointIndex(m), 0) << m;
  }
  EXPECT_EQ(f.AnalogIndex("Fz1"), 2);
  // Events alternate sides for each kind and lie inside the recording.
  ASSERT_GE(f.events.size(), 6u);
  for (const auto& e : f.events) {
    EXPECT_GE(e.time_s, f.FrameTime(0));
    EXPECT_LE(e.time_s, f.FrameTime(f.frame_count - 1));
    EXPECT_TRUE(e.context == "Left" || e.context == "Right") << e.context;
  }
  // Heel markers sit near the floor (lab z up, mm -> m): between 0 and 0.4 m.
  const int heel = f.PointIndex("LHEE");
  for (size_t i = 0; i < f.frame_count; ++i) {
    const double z = f.Point(i, static_cast<size_t>(heel)).z;
    if (!std::isnan(z)) {
      EXPECT_GT(z, 0.0);
      EXPECT_LT(z, 0.4);
    }
  }
}

TEST(C3dRealData, TreadmillWithEvents) {
  const auto path = RealFile("gaitalytics_treadmill_events.c3d");
  ANKLETUNE_REQUIRE_REALDATA(path);
  const File f = ReadC3d(path);
  EXPECT_EQ(f.events.size(), 43u);
  EXPECT_GE(f.PointIndex("LASIS"), 0);
  EXPECT_EQ(f.analog_channel_count(), 24u);
  EXPECT_EQ(f.analog_samples_per_frame, 10u);
  // 12 s of walking at 100 Hz.
  EXPECT_NEAR(static_cast<double>(f.frame_count) / f.point_rate_hz, 12.0, 0.1);
}

}  // namespace
}  // namespace ankletune::datasets::c3d
