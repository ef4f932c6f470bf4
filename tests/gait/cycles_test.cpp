// Stride segmentation: exclusions with reasons, drop-first/keep, reported
// reductions, and time normalisation against closed-form signals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "datasets/input_error.h"
#include "gait/cycles.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-12;

// Regular walking: left strikes every 1.5 s, right half-way, toe-offs at 60 %.
GaitEvents Regular(size_t strides) {
  GaitEvents ev;
  for (size_t i = 0; i <= strides; ++i) {
    const double t = 1.0 + 1.5 * static_cast<double>(i);
    ev.foot_strike_s[0].push_back(t);
    ev.toe_off_s[0].push_back(t + 0.9);
    ev.foot_strike_s[1].push_back(t + 0.75);
    ev.toe_off_s[1].push_back(t + 0.75 + 0.9);
  }
  return ev;
}

size_t Kept(const std::vector<Stride>& s) {
  size_t n = 0;
  for (const Stride& x : s) n += x.kept;
  return n;
}

TEST(Cycles, DropsFirstAndKeepsAsked) {
  StrideOptions o;
  const std::vector<Stride> s = SegmentStrides(Regular(200), datasets::Side::kLeft, o);
  ASSERT_EQ(s.size(), 200u);
  EXPECT_EQ(Kept(s), 175u);
  EXPECT_FALSE(s[24].kept);
  EXPECT_NE(s[24].exclusion_reason.find("first 25"), std::string::npos);
  EXPECT_TRUE(s[25].kept);
  EXPECT_NEAR(s[25].start_s, 1.0 + 1.5 * 25, kTolerance);
  EXPECT_NEAR(s[25].toe_off_s, s[25].start_s + 0.9, kTolerance);
  EXPECT_TRUE(Summarise(s, o).reduction.empty());
}

TEST(Cycles, FewerThanAskedIsReported) {
  StrideOptions o;
  const std::vector<Stride> s = SegmentStrides(Regular(145), datasets::Side::kRight, o);
  const StrideReport r = Summarise(s, o);
  EXPECT_EQ(r.kept, 145u - 25u);
  EXPECT_EQ(r.reduction.rfind("120 strides kept, 175 asked", 0), 0u) << r.reduction;
}

TEST(Cycles, ImplausibleStridesAreExcludedWithReasons) {
  GaitEvents ev = Regular(40);
  // A missed left strike: one 3.0 s stride containing two right strikes.
  ev.foot_strike_s[0].erase(ev.foot_strike_s[0].begin() + 30);
  // A missing toe-off.
  ev.toe_off_s[0].erase(ev.toe_off_s[0].begin() + 33);
  StrideOptions o;
  o.drop_first = 0;
  o.gap_intervals_s = {{1.0 + 1.5 * 35 + 0.2, 1.0 + 1.5 * 35 + 0.4}};
  const std::vector<Stride> s = SegmentStrides(ev, datasets::Side::kLeft, o);
  auto find = [&](double start) -> const Stride& {
    for (const Stride& x : s)
      if (std::abs(x.start_s - start) < 1e-9) return x;
    ADD_FAILURE() << "no stride at " << start;
    return s.front();
  };
  const Stride& long_stride = find(1.0 + 1.5 * 29);
  EXPECT_FALSE(long_stride.kept);
  EXPECT_NE(long_stride.exclusion_reason.find("deviates"), std::string::npos)
      << long_stride.exclusion_reason;
  const Stride& no_toe_off = find(1.0 + 1.5 * 33);
  EXPECT_EQ(no_toe_off.exclusion_reason, "no toe-off detected inside the stride");
  const Stride& gap = find(1.0 + 1.5 * 35);
  EXPECT_NE(gap.exclusion_reason.find("marker gap"), std::string::npos) << gap.exclusion_reason;
  EXPECT_EQ(Kept(s), 39u - 3u);
}

TEST(Cycles, AlternationViolationIsExcluded) {
  GaitEvents ev = Regular(20);
  ev.foot_strike_s[1].erase(ev.foot_strike_s[1].begin() + 10);
  StrideOptions o;
  o.drop_first = 0;
  const std::vector<Stride> s = SegmentStrides(ev, datasets::Side::kLeft, o);
  EXPECT_NE(s[10].exclusion_reason.find("0 contralateral"), std::string::npos)
      << s[10].exclusion_reason;
  EXPECT_EQ(Kept(s), 19u);
}

// drop_first_auto: of n detected strides, min(25, n - 175) are dropped.
TEST(Cycles, AutoDropFirstLeavesTheStridesAsked) {
  StrideOptions o;
  o.drop_first_auto = true;
  struct Case {
    size_t strides, dropped;
  };
  for (const Case c : {Case{200, 25}, Case{230, 25}, Case{190, 15}, Case{175, 0}, Case{43, 0}}) {
    const std::vector<Stride> s = SegmentStrides(Regular(c.strides), datasets::Side::kLeft, o);
    ASSERT_EQ(s.size(), c.strides);
    EXPECT_EQ(DropFirstFor(c.strides, o), c.dropped) << c.strides;
    const StrideReport r = Summarise(s, o);
    EXPECT_EQ(r.dropped_first, c.dropped) << c.strides;
    EXPECT_EQ(r.kept, std::min<size_t>(c.strides - c.dropped, 175u)) << c.strides;
    // The first kept stride is the one after the dropped ones.
    EXPECT_TRUE(s[c.dropped].kept) << c.strides;
    if (c.dropped > 0) {
      EXPECT_FALSE(s[c.dropped - 1].kept) << c.strides;
    }
    // Fewer than 25 dropped is said, with the numbers.
    EXPECT_EQ(r.drop_note.empty(), c.dropped == 25u) << r.drop_note;
  }
  const StrideReport r = Summarise(SegmentStrides(Regular(43), datasets::Side::kLeft, o), o);
  EXPECT_NE(r.drop_note.find("0 of 43 detected strides dropped"), std::string::npos) << r.drop_note;
  // An explicit smaller count stays an upper bound.
  o.drop_first = 5;
  EXPECT_EQ(DropFirstFor(200, o), 5u);
  EXPECT_EQ(DropFirstFor(178, o), 3u);
  // Without auto, exactly drop_first.
  o.drop_first_auto = false;
  EXPECT_EQ(DropFirstFor(43, o), 5u);
}

TEST(Cycles, FootContactsRunFromStrikeToTheSameFootsToeOff) {
  GaitEvents ev = Regular(4);  // 5 strikes per foot, toe-off 0.9 s after each
  const std::vector<FootContact> all = FootContacts(ev, datasets::Side::kRight);
  ASSERT_EQ(all.size(), 5u);
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].side, datasets::Side::kRight);
    EXPECT_NEAR(all[i].strike_s, 1.75 + 1.5 * static_cast<double>(i), kTolerance);
    EXPECT_NEAR(all[i].toe_off_s, all[i].strike_s + 0.9, kTolerance);
  }
  // A missed toe-off: that strike's stance is incomplete (the next toe-off
  // comes after the next strike), so it is no contact; likewise the last
  // strike when the record ends before its toe-off.
  ev.toe_off_s[0].erase(ev.toe_off_s[0].begin() + 2);
  ev.toe_off_s[0].pop_back();
  const std::vector<FootContact> left = FootContacts(ev, datasets::Side::kLeft);
  ASSERT_EQ(left.size(), 3u);
  EXPECT_NEAR(left[0].strike_s, 1.0, kTolerance);
  EXPECT_NEAR(left[1].strike_s, 2.5, kTolerance);
  EXPECT_NEAR(left[2].strike_s, 5.5, kTolerance);
  EXPECT_NEAR(left[2].toe_off_s, 6.4, kTolerance);
}

TEST(Cycles, InvalidOptionsAreRejected) {
  StrideOptions o;
  o.min_stride_s = 2.0;
  o.max_stride_s = 1.0;
  EXPECT_THROW(SegmentStrides(Regular(5), datasets::Side::kLeft, o), datasets::InputError);
}

TEST(Cycles, NormaliseCycleSamplesLinearSignalsExactly) {
  std::vector<double> t, x;
  for (int i = 0; i <= 500; ++i) {
    t.push_back(0.01 * i);
    x.push_back(3.0 * 0.01 * i - 1.0);
  }
  const std::vector<double> y = NormaliseCycle(t, x, 1.234, 2.789);
  ASSERT_EQ(y.size(), 101u);
  for (size_t p = 0; p < 101; ++p) {
    const double tp = 1.234 + (2.789 - 1.234) * static_cast<double>(p) / 100.0;
    EXPECT_NEAR(y[p], 3.0 * tp - 1.0, 1e-12) << p;
  }
  // Beyond the record: NaN, never extrapolated.
  const std::vector<double> out = NormaliseCycle(t, x, 4.5, 5.5, 11);
  EXPECT_FALSE(std::isnan(out[0]));
  EXPECT_TRUE(std::isnan(out[10]));
}

// Time stamps read from a file (decimal "8.95" ... "9.05") and a cycle end
// computed from a grid, 7.24 + 1.8 = 9.040000000000001, one rounding step
// past the 9.04 stamp (the CoP case). The cycle's last point is the
// 9.04 sample: neither mixed with the empty 9.05 sample after it (NaN
// before) nor lost when 9.04 is the last stamp of the record.
TEST(Cycles, NormaliseCycleEndOneRoundingStepPastAStampIsThatSample) {
  std::vector<double> t, x;
  for (int i = 0; i <= 10; ++i) {
    char stamp[16];
    std::snprintf(stamp, sizeof stamp, "%.2f", 8.95 + 0.01 * i);
    t.push_back(std::strtod(stamp, nullptr));
    x.push_back(i < 10 ? 100.0 + i : std::nan(""));  // 9.05: unloaded, empty
  }
  const double end_s = 7.24 + 1.8;
  ASSERT_GT(end_s, t[9]);  // the rounding step this test is about
  const auto y = NormaliseCycle(t, x, t[0], end_s, 10);
  EXPECT_DOUBLE_EQ(y.front(), 100.0);
  EXPECT_DOUBLE_EQ(y.back(), 109.0);
  for (size_t p = 0; p < y.size(); ++p) EXPECT_NEAR(y[p], 100.0 + static_cast<double>(p), 1e-9) << p;
  t.pop_back();
  x.pop_back();
  const auto z = NormaliseCycle(t, x, t[0], end_s, 10);
  EXPECT_DOUBLE_EQ(z.back(), 109.0);
}

TEST(Cycles, MeanAcrossIgnoresNaN) {
  const MeanCurve m = MeanAcross({{1.0, 2.0, std::nan("")}, {3.0, 6.0, std::nan("")}});
  EXPECT_NEAR(m.mean[0], 2.0, kTolerance);
  EXPECT_NEAR(m.mean[1], 4.0, kTolerance);
  EXPECT_NEAR(m.sd[1], std::sqrt(8.0), kTolerance);
  EXPECT_TRUE(std::isnan(m.mean[2]));
}

}  // namespace
}  // namespace ankletune::gait
