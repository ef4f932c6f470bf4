// Gait events on generated sessions with known foot strikes and toe-offs:
// each method's median error must be <= 1 sample (10 ms at 100 Hz).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "datasets/input_error.h"
#include "datasets/synth/session_generator.h"
#include "gait/events.h"
#include "gait/pipeline.h"

namespace ankletune::gait {
namespace {

constexpr double kOneSample_s = 0.01;
constexpr double kMatchWindow_s = 0.2;

struct Errors {
  std::vector<double> abs_s;
  size_t missed = 0;
  size_t extra = 0;
};

// Each true event matched to the nearest detected one.
Errors Compare(const std::vector<double>& truth, const std::vector<double>& found) {
  Errors e;
  for (double t : truth) {
    double best = 1e9;
    for (double f : found) best = std::min(best, std::abs(f - t));
    if (best <= kMatchWindow_s) e.abs_s.push_back(best);
    else ++e.missed;
  }
  e.extra = found.size() > e.abs_s.size() ? found.size() - e.abs_s.size() : 0;
  return e;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 1e9 : v[v.size() / 2];
}

class EventsOnGeneratedSession : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    datasets::synth::SessionGeneratorOptions o;
    o.strides = 40;
    o.seed = 11;
    generated_ = new datasets::synth::GeneratedSession(datasets::synth::GenerateSession(o));
    pre_ = new PreprocessedSession(Preprocess(generated_->session));
  }
  static void TearDownTestSuite() {
    delete pre_;
    delete generated_;
  }
  void ExpectAccurate(EventMethod method, int side) {
    const GaitEvents ev = DetectEvents(*pre_, method);
    const auto& truth = generated_->truth;
    const Errors fs = Compare(truth.foot_strike_s[side], ev.foot_strike_s[side]);
    const Errors to = Compare(truth.toe_off_s[side], ev.toe_off_s[side]);
    EXPECT_LE(Median(fs.abs_s), kOneSample_s) << ToString(method) << " side " << side;
    EXPECT_LE(Median(to.abs_s), kOneSample_s) << ToString(method) << " side " << side;
    // Events at the very start/end of the record may be unobservable.
    EXPECT_LE(fs.missed, 1u);
    EXPECT_LE(to.missed, 1u);
    EXPECT_LE(fs.extra, 0u);
    EXPECT_LE(to.extra, 0u);
  }
  static datasets::synth::GeneratedSession* generated_;
  static PreprocessedSession* pre_;
};
datasets::synth::GeneratedSession* EventsOnGeneratedSession::generated_ = nullptr;
PreprocessedSession* EventsOnGeneratedSession::pre_ = nullptr;

TEST_F(EventsOnGeneratedSession, ForceMatBothFeet) {
  ExpectAccurate(EventMethod::kForceMat, 0);
  ExpectAccurate(EventMethod::kForceMat, 1);
}

TEST_F(EventsOnGeneratedSession, MarkersBothFeet) {
  ExpectAccurate(EventMethod::kMarkers, 0);
  ExpectAccurate(EventMethod::kMarkers, 1);
}

TEST_F(EventsOnGeneratedSession, ProsthesisLogOnProstheticSideOnly) {
  ExpectAccurate(EventMethod::kProsthesisLog, 0);
  const GaitEvents ev = DetectEvents(*pre_, EventMethod::kProsthesisLog);
  EXPECT_TRUE(ev.foot_strike_s[1].empty());
}

TEST_F(EventsOnGeneratedSession, AgreementReportMatchesEveryEvent) {
  const GaitEvents a = DetectEvents(*pre_, EventMethod::kForceMat);
  const GaitEvents b = DetectEvents(*pre_, EventMethod::kMarkers);
  const auto rows = CompareEvents(EventMethod::kForceMat, a, EventMethod::kMarkers, b);
  ASSERT_EQ(rows.size(), 4u);
  for (const EventAgreement& r : rows) {
    EXPECT_GE(r.matched + 1, r.n_a) << r.side << " " << r.kind;
    EXPECT_LE(r.median_abs_diff_s, 2 * kOneSample_s) << r.side << " " << r.kind;
  }
}

TEST(Events, MissingChannelsAreNamed) {
  datasets::synth::SessionGeneratorOptions o;
  o.strides = 5;
  o.include_force_mat = false;
  o.include_prosthesis = false;
  const auto g = datasets::synth::GenerateSession(o);
  try {
    DetectEvents(g.session, EventMethod::kForceMat);
    FAIL() << "expected InputError";
  } catch (const datasets::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cop.csv"), std::string::npos) << e.what();
  }
  try {
    DetectEvents(g.session, EventMethod::kProsthesisLog);
    FAIL() << "expected InputError";
  } catch (const datasets::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("prosthesis.csv"), std::string::npos) << e.what();
  }
  datasets::Session no_heel = g.session;
  no_heel.markers.markers.erase(no_heel.markers.markers.begin() + 4);  // LHEE
  try {
    DetectEvents(no_heel, EventMethod::kMarkers);
    FAIL() << "expected InputError";
  } catch (const datasets::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LHEE"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseEventMethod("kinect"), datasets::InputError);
  EXPECT_EQ(ParseEventMethod("markers"), EventMethod::kMarkers);
}

TEST(Events, FlatForceFindsNoEventsAndSaysSo) {
  datasets::synth::SessionGeneratorOptions o;
  o.strides = 5;
  auto g = datasets::synth::GenerateSession(o);
  for (double& f : g.session.cop.left.force_vt_n) f = 1.0;
  for (double& f : g.session.cop.right.force_vt_n) f = 1.0;
  EXPECT_THROW(DetectEvents(g.session, EventMethod::kForceMat), datasets::InputError);
}

// Force-mat events of a left-foot load sampled at rate_hz (right unloaded).
GaitEvents LeftLoadEvents(const std::vector<double>& load, double rate_hz) {
  datasets::Session s;
  for (size_t i = 0; i < load.size(); ++i) {
    s.cop.time_s.push_back(static_cast<double>(i) / rate_hz);
    s.cop.left.force_vt_n.push_back(load[i]);
    s.cop.right.force_vt_n.push_back(0.0);
    for (datasets::FootCop* f : {&s.cop.left, &s.cop.right}) {
      f->cop_ml_m.push_back(0.0);
      f->cop_ap_m.push_back(0.0);
    }
  }
  PreprocessedSession pre;
  pre.source = &s;
  pre.has_force = true;
  return DetectEvents(pre, EventMethod::kForceMat);
}

// Force-mat onsets and offsets on a 65 Hz ramp of 50.6 N per sample: the
// sample below the 30 N threshold already carries 25.5 N, so the load left
// zero 25.5 / 50.6 of a step before it (closed form), not at it (7.8 ms
// late before). The unloading ramp ends 110, 60, 10, 0 N: the force reaches
// zero 10 / 50 of a step after the 10 N sample, which is below the 15 N
// release level.
TEST(ForceMatEvents, OnsetAndOffsetInterpolatedBetweenTheBracketingSamples) {
  constexpr double kRate = 65.0;
  const std::vector<double> load = {0, 0, 0, 0, 25.5, 76.1, 126.7, 177.3, 227.9, 278.5,
                                    300, 300, 300, 300, 300, 300, 300, 300, 300, 300,
                                    300, 300, 300, 260, 210, 160, 110, 60, 10, 0,
                                    0, 0, 0, 0, 0};
  const GaitEvents ev = LeftLoadEvents(load, kRate);
  ASSERT_EQ(ev.foot_strike_s[0].size(), 1u);
  ASSERT_EQ(ev.toe_off_s[0].size(), 1u);
  EXPECT_NEAR(ev.foot_strike_s[0][0], (4.0 - 25.5 / 50.6) / kRate, 1e-9);
  EXPECT_NEAR(ev.toe_off_s[0][0], (28.0 + 10.0 / 50.0) / kRate, 1e-9);
}

// A load the import could not give to one foot (a split-belt frame where
// both feet load one belt) is NaN. A strike inside it cannot be placed: the
// first loaded sample after it (here 12 steps into the stance) is no strike,
// and a toe-off inside such a stretch is no toe-off. The next contact,
// after known unloaded samples, keeps both events.
TEST(ForceMatEvents, NoEventsTakenAtTheEdgeOfUnknownLoad) {
  constexpr double kRate = 100.0;
  const double nan = std::nan("");
  std::vector<double> load(120, 0.0);
  for (size_t i = 10; i < 40; ++i) load[i] = 400.0;  // loaded, onset inside NaN
  for (size_t i = 5; i < 15; ++i) load[i] = nan;
  for (size_t i = 35; i < 45; ++i) load[i] = nan;     // offset inside NaN
  for (size_t i = 60; i < 100; ++i) load[i] = 400.0;  // a clean contact: steps 60-99
  const GaitEvents ev = LeftLoadEvents(load, kRate);
  ASSERT_EQ(ev.foot_strike_s[0].size(), 1u);
  ASSERT_EQ(ev.toe_off_s[0].size(), 1u);
  // A step load: the onset at the first loaded sample, the offset at the last.
  EXPECT_NEAR(ev.foot_strike_s[0][0], 60.0 / kRate, 1e-9);
  EXPECT_NEAR(ev.toe_off_s[0][0], 99.0 / kRate, 1e-9);
}

}  // namespace
}  // namespace ankletune::gait
