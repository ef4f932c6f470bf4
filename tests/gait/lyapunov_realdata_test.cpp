// AMI delay and FNN dimension on real treadmill walking: the CoM of Moore,
// Hnat & van den Bogert (2015) from ../shared/realdata (skipped when absent),
// its run of left strides resampled to 100 samples per stride on average,
// as the paper does. Its Table reports τ ≈ 7-10 samples and d ≈ 3-4 for CoM velocity
// at 0.65 m/s; this faster walker gives τ = 8 / 15 / 11 (ML / AP / VT) and
// d = 5 / 4 / 4 on 43 strides. The bounds are the range gait series take, not
// a fit to these numbers: a broken AMI (τ = 1 or the half period) or FNN
// (d = 1-2 or ≥ 6) falls outside.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "datasets/csv_table.h"
#include "gait/filtfilt.h"
#include "gait/lyapunov.h"
#include "gait/signal.h"
#include "gait/stride_normalise.h"
#include "tests/realdata.h"

namespace ankletune::gait {
namespace {

TEST(LyapunovRealData, Moore2013ComDelayAndDimension) {
  const std::filesystem::path dir = ANKLETUNE_REALDATA_DIR;
  const auto data = dir / "moore2013_UnpertPre_data.csv";
  const auto events = dir / "moore2013_UnpertPre_event.csv";
  ANKLETUNE_REQUIRE_REALDATA(data);
  ANKLETUNE_REQUIRE_REALDATA(events);
  const datasets::CsvTable t = datasets::ReadCsv(data);
  const datasets::CsvTable e = datasets::ReadCsv(events);
  const std::vector<double>& time = t.Column("time");
  std::vector<double> strikes;
  for (double s : e.Column("lhs")) {
    if (std::isfinite(s) && s > time.front() && s < time.back()) strikes.push_back(s);
  }
  ASSERT_GE(strikes.size(), 40u);
  // The recording's clock is close to, not exactly, 100 Hz: resample first.
  const std::vector<double> uniform = UniformTime(time.front(), time.back(), 100.0);
  // Moore's axes: x anteroposterior, y vertical, z mediolateral.
  const char* columns[3] = {"COM_z", "COM_x", "COM_y"};
  LyapunovOptions o;
  o.tracked_strides = 4;  // 43 strides: λ is not the point here
  o.long_from = 2;
  o.long_to = 4;
  for (int d = 0; d < 3; ++d) {
    SCOPED_TRACE(columns[d]);
    const std::vector<double> pos = ResampleLinear(time, t.Column(columns[d]), uniform);
    const std::vector<double> vel = FirstDifference(LowPass(2, 10.0, 100.0, pos), 0.01);
    const std::vector<double> x = NormaliseRun(uniform, vel, strikes, 100);
    const LyapunovResult r = ComputeLyapunov(x, o);
    RecordProperty(std::string(columns[d]) + "_delay", static_cast<int>(r.delay));
    RecordProperty(std::string(columns[d]) + "_dim", static_cast<int>(r.dim));
    EXPECT_GE(r.delay, 5u) << "τ " << r.delay;
    EXPECT_LE(r.delay, 16u) << "τ " << r.delay;
    EXPECT_GE(r.dim, 3u) << "d " << r.dim;
    EXPECT_LE(r.dim, 5u) << "d " << r.dim;
  }
}

}  // namespace
}  // namespace ankletune::gait
