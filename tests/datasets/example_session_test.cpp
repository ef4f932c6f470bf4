// The bundled example session: validate accepts it, and it is what
// MakeExampleSession makes (so the generator is the one source of it).
// Regenerate with: ANKLETUNE_WRITE_EXAMPLE=1 build/tests/datasets/datasets_example_session_test
#include "datasets/example_session.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "datasets/session_io.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

// Half the last written decimal: 3 decimals in mm, 4 in deg and N·m.
constexpr double kPositionTolerance_m = 0.5e-6 + 1e-12;
constexpr double kAngleTolerance_rad = units::DegToRad(0.5e-4) + 1e-12;
constexpr double kMomentTolerance_nm = 0.5e-4 + 1e-12;
constexpr size_t kMaxExampleBytes = 300 * 1024;

const std::filesystem::path kExampleDir =
    std::filesystem::path(ANKLETUNE_SOURCE_DIR) / "datasets/example/session_example";

class ExampleSessionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (std::getenv("ANKLETUNE_WRITE_EXAMPLE")) WriteSession(kExampleDir, MakeExampleSession());
  }
};

TEST_F(ExampleSessionTest, ReadsAndMatchesTheGenerator) {
  ASSERT_TRUE(std::filesystem::is_directory(kExampleDir)) << kExampleDir;
  const Session read = ReadSession(kExampleDir);
  const Session made = MakeExampleSession();
  EXPECT_EQ(read.meta.subject.id, made.meta.subject.id);
  ASSERT_EQ(read.markers.size(), made.markers.size());
  ASSERT_EQ(read.markers.markers.size(), made.markers.markers.size());
  for (size_t k = 0; k < made.markers.markers.size(); ++k) {
    const auto& a = read.markers.markers[k].position_m;
    const auto& b = made.markers.markers[k].position_m;
    for (size_t i = 0; i < b.size(); ++i) {
      if (std::isnan(b[i].x)) continue;  // gap in the generator's output
      ASSERT_NEAR(a[i].x, b[i].x, kPositionTolerance_m) << k << " " << i;
      ASSERT_NEAR(a[i].y, b[i].y, kPositionTolerance_m) << k << " " << i;
      ASSERT_NEAR(a[i].z, b[i].z, kPositionTolerance_m) << k << " " << i;
    }
  }
  ASSERT_EQ(read.prosthesis.size(), made.prosthesis.size());
  for (size_t i = 0; i < made.prosthesis.size(); ++i) {
    ASSERT_NEAR(read.prosthesis.ankle_angle_rad[i], made.prosthesis.ankle_angle_rad[i],
                kAngleTolerance_rad);
    ASSERT_NEAR(read.prosthesis.ankle_moment_nm[i], made.prosthesis.ankle_moment_nm[i],
                kMomentTolerance_nm);
  }
  EXPECT_EQ(read.recorded_events.size(), made.recorded_events.size());
}

TEST_F(ExampleSessionTest, HasTheKnownGapsAndIsSmall) {
  const Session s = ReadSession(kExampleDir);
  ASSERT_EQ(s.marker_gaps.filled.size(), 1u);
  EXPECT_EQ(s.marker_gaps.filled[0].marker, "LHEE");
  EXPECT_EQ(s.marker_gaps.filled[0].start_frame, kExampleShortGapStart);
  EXPECT_EQ(s.marker_gaps.filled[0].length_frames, kExampleShortGapFrames);
  ASSERT_EQ(s.marker_gaps.left.size(), 1u);
  EXPECT_EQ(s.marker_gaps.left[0].marker, "RTOE");
  EXPECT_EQ(s.marker_gaps.left[0].length_frames, kExampleLongGapFrames);
  size_t bytes = 0;
  for (const auto& e : std::filesystem::directory_iterator(kExampleDir)) {
    bytes += static_cast<size_t>(e.file_size());
  }
  EXPECT_LT(bytes, kMaxExampleBytes);
}

TEST_F(ExampleSessionTest, EventsFollowTheStrideAndStanceFraction) {
  // Closed form: left strikes at 0.1 + k·1.47 s, right half a stride later,
  // toe-off 0.6 of a stride after each strike.
  const Session s = MakeExampleSession();
  constexpr double kStride_s = 1.47;
  for (const GaitEvent& e : s.recorded_events) {
    double t0 = 0.1 + (e.side == Side::kRight ? kStride_s / 2 : 0.0);
    if (e.kind == EventKind::kToeOff) t0 += 0.6 * kStride_s;
    const double k = (e.time_s - t0) / kStride_s;
    EXPECT_NEAR(k, std::round(k), 1e-9) << e.time_s;
  }
}

}  // namespace
}  // namespace ankletune::datasets
