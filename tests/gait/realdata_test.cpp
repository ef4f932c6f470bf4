// The public walking recordings (../shared/realdata), imported with the
// shipped maps (datasets/example/maps) and analysed: each test asserts what
// the recording physically implies, computed here independently where
// possible, never a number copied from a run.
//   - force-plate foot strikes (gait::DetectEvents and a plain threshold
//     detector written here) agree with the recorded events within 2 frames,
//     marker-method strikes within 8 frames (they mark the heel's forward
//     extreme, before the load onset);
//   - the CoP of a single-foot contact lies inside the plate outline;
//   - recorded events alternate between the feet;
//   - the pendulum length l (CoM to heel at foot strike) is 0.8-1.1 m;
//   - Moore: walking speed from the foot markers matches the belt speed
//     within 5 %, ankle quasi-stiffness of each side over controlled
//     dorsiflexion is that of a human ankle, and Lyapunov exponents come
//     from fewer than 150 strides with the reduction stated, never padded;
//   - the analysis as `ankletune analyze` runs it (drop-first auto, short
//     trials per step): l, CoM, XcoM and MOS per step on the overground
//     trial's three plate contacts, checked against a plainer computation
//     written here; Lyapunov exponents of the Moore trial with its default
//     options; the Moore right CoP (unusable in the recording) said so.
// Skips with a message when the recordings are absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets/c3d_reader.h"
#include "datasets/force_plate.h"
#include "datasets/import.h"
#include "datasets/units.h"
#include "gait/analysis.h"
#include "gait/com.h"
#include "gait/events.h"
#include "gait/lyapunov.h"
#include "gait/stability.h"
#include "gait/stride_normalise.h"
#include "tests/realdata.h"

namespace ankletune {
namespace {

using datasets::EventKind;
using datasets::Session;
using datasets::Side;

constexpr double kFrameTolerance = 2.0;      // frames, the issue's agreement
constexpr double kThresholdRiseFrames = 1.0; // see ExpectStrikesMatchRecorded
constexpr double kSpeedTolerance = 0.05;     // relative
constexpr double kThresholdN = 20.0;         // the in-test strike detector
constexpr size_t kMinSwingFrames = 5;        // 50 ms of swing before a strike
// The coordinate method (Zeni 2008) marks the heel's forward extreme, which
// comes before the plate's load onset (here by 40-60 ms); the issue's
// 2-frame agreement is for the force-plate method.
constexpr double kMarkerFrameTolerance = 8.0;
// The analysis filters the markers (4th-order 5 Hz) and smooths the CoP
// (10-sample moving average, which also trims ~5 samples off each end of a
// contact); the reference below uses neither. Seen: ML 2.4 mm, AP 8 mm,
// CoM 0.3 mm apart.
constexpr double kComTolerance_m = 0.002;
// Controlled-dorsiflexion stiffness, analysis vs raw: the 2nd-order 5 Hz
// filter rounds the phase's end points, and detected events differ from
// the recorded ones by a frame or two.
constexpr double kStiffnessTolerance = 0.05;  // relative; seen 0.2-0.8 %
constexpr double kMosMlTolerance_m = 0.005;
constexpr double kMosApTolerance_m = 0.015;

std::filesystem::path Real(const char* name) {
  return std::filesystem::path(ANKLETUNE_REALDATA_DIR) / name;
}
std::filesystem::path Map(const char* name) {
  return std::filesystem::path(ANKLETUNE_SOURCE_DIR) / "datasets/example/maps" / name;
}

struct Imported {
  Session session;
  datasets::ImportReport report;
};

Imported Import(const char* file, const char* map, datasets::ImportOptions options = {}) {
  Imported out;
  out.session = datasets::ImportRecording(Real(file), datasets::ReadImportMap(Map(map)),
                                          &out.report, options);
  return out;
}

#define SKIP_IF_ABSENT(file) ANKLETUNE_REQUIRE_REALDATA(Real(file))

std::vector<double> Recorded(const Session& s, Side side, EventKind kind) {
  std::vector<double> t;
  for (const auto& e : s.recorded_events) {
    if (e.side == side && e.kind == kind) t.push_back(e.time_s);
  }
  return t;
}

double Nearest(const std::vector<double>& v, double t) {
  double best = 1e9;
  for (double x : v) best = std::min(best, std::fabs(x - t));
  return best;
}

// Onsets of the foot's vertical force: a frame >= threshold after a swing of
// kMinSwingFrames frames below it (an unknown load, NaN, is not below); the
// swing guard ignores the force bouncing around the threshold at toe-off.
std::vector<double> ThresholdStrikes(const Session& s, Side side) {
  const auto& f = side == Side::kLeft ? s.cop.left.force_vt_n : s.cop.right.force_vt_n;
  std::vector<double> t;
  for (size_t i = kMinSwingFrames; i < f.size(); ++i) {
    if (!(f[i] >= kThresholdN)) continue;
    bool swing = true;
    for (size_t k = 1; k <= kMinSwingFrames; ++k) swing &= f[i - k] < kThresholdN;
    if (swing) t.push_back(s.cop.time_s[i]);
  }
  return t;
}

// Every detected strike has a recorded strike of the same side within two
// frames; returns how many were checked. A recorded strike that marks the
// first sample above a load threshold (Moore's: the first sample >= 20 N)
// comes after the onset the force-mat detector reports (where the load
// leaves zero) by the ramp's rise, at most one frame more: a detection may
// precede the recorded strike by that much, never follow it by more than two.
size_t ExpectStrikesMatchRecorded(const Session& s, const std::vector<double> detected[2],
                                  const char* what) {
  const double tol = kFrameTolerance / s.meta.marker_rate_hz + 1e-9;
  const double rise = kThresholdRiseFrames / s.meta.marker_rate_hz;
  size_t n = 0;
  for (int side = 0; side < 2; ++side) {
    const auto rec = Recorded(s, side == 0 ? Side::kLeft : Side::kRight, EventKind::kFootStrike);
    for (double t : detected[side]) {
      const auto after = std::lower_bound(rec.begin(), rec.end(), t);
      const bool early_ok = after != rec.end() && *after - t <= tol + rise;
      EXPECT_TRUE(Nearest(rec, t) <= tol || early_ok)
          << what << " side " << side << " strike at " << t << " s";
      ++n;
    }
  }
  return n;
}

void ExpectForcePlateStrikesMatch(const Session& s, size_t min_strikes) {
  const gait::GaitEvents ev = gait::DetectEvents(s, gait::EventMethod::kForceMat);
  EXPECT_GE(ExpectStrikesMatchRecorded(s, ev.foot_strike_s, "DetectEvents(force mat)"), min_strikes);
  std::vector<double> simple[2] = {ThresholdStrikes(s, Side::kLeft), ThresholdStrikes(s, Side::kRight)};
  EXPECT_GE(ExpectStrikesMatchRecorded(s, simple, "threshold detector"), min_strikes);
}

// Recorded events alternate: strikes L R L R ..., toe-offs likewise, and
// each foot's strikes and toe-offs interleave.
void ExpectEventsAlternate(const Session& s) {
  for (EventKind kind : {EventKind::kFootStrike, EventKind::kToeOff}) {
    std::vector<Side> sides;
    for (const auto& e : s.recorded_events) {
      if (e.kind == kind) sides.push_back(e.side);
    }
    ASSERT_GE(sides.size(), 2u);
    for (size_t i = 1; i < sides.size(); ++i) {
      EXPECT_NE(sides[i], sides[i - 1]) << datasets::ToString(kind) << " #" << i;
    }
  }
  for (Side side : {Side::kLeft, Side::kRight}) {
    std::vector<EventKind> kinds;
    for (const auto& e : s.recorded_events) {
      if (e.side == side) kinds.push_back(e.kind);
    }
    for (size_t i = 1; i < kinds.size(); ++i) {
      EXPECT_NE(kinds[i], kinds[i - 1]) << datasets::ToString(side) << " event #" << i;
    }
  }
}

// eq. 1 CoM and l = mean |CoM - heel| at the recorded strikes of `side`.
double PendulumLength(const Session& s, Side side) {
  const auto pelvis = gait::PelvisMarkers([&](const char* r) { return s.MarkerForRole(r); });
  const gait::ComTrack com = gait::ComFromPelvis(s.markers.time_s, pelvis, 1.0 / s.meta.marker_rate_hz);
  const auto* heel = s.MarkerForRole(side == Side::kLeft ? "LHEE" : "RHEE");
  EXPECT_NE(heel, nullptr);
  return gait::PendulumLengthAtStrikes(com, *heel, Recorded(s, side, EventKind::kFootStrike)).l_m;
}

// Session coordinates of a lab point through the report's axes string.
datasets::Vec3 ToSession(const datasets::Vec3& lab, const std::string& axes) {
  // "ml=+x ap=+y vt=+z"
  auto axis = [&](size_t at) { return datasets::ParseSignedAxis(axes.substr(at, 2), "axes"); };
  const datasets::SignedAxis a[3] = {axis(3), axis(9), axis(15)};
  auto c = [&](const datasets::SignedAxis& s) {
    return s.sign * (s.lab_axis == 0 ? lab.x : s.lab_axis == 1 ? lab.y : lab.z);
  };
  return datasets::Vec3{c(a[0]), c(a[1]), c(a[2])};
}

// In single-foot contact (one foot loaded) the foot's CoP is inside the
// outline of a plate.
void ExpectSingleFootCopInsidePlates(const Imported& im, const char* file) {
  const auto c3d = datasets::c3d::ReadC3d(Real(file));
  auto plates = datasets::ReadForcePlateGeometry(c3d);
  ASSERT_FALSE(plates.empty());
  for (auto& p : plates) {
    for (auto& corner : p.corners_m) corner = ToSession(corner, im.report.axes);
  }
  const Session& s = im.session;
  size_t checked = 0;
  for (size_t i = 0; i < s.cop.size(); ++i) {
    const bool l = !std::isnan(s.cop.left.cop_ml_m[i]);
    const bool r = !std::isnan(s.cop.right.cop_ml_m[i]);
    if (l == r) continue;
    const auto& foot = l ? s.cop.left : s.cop.right;
    const datasets::Vec3 cop{foot.cop_ml_m[i], foot.cop_ap_m[i], 0.0};
    bool inside = false;
    for (const auto& p : plates) {
      // Contains() works in the plate plane; the CoP has no height here.
      datasets::Vec3 q = cop;
      q.z = p.Centre().z;
      inside |= p.Contains(q);
    }
    EXPECT_TRUE(inside) << "frame " << i << " CoP (" << cop.x << ", " << cop.y << ")";
    ++checked;
  }
  EXPECT_GT(checked, 50u);
}

gait::AnalysisOptions CommandLineOptions();

// --- PiG overground -----------------------------------------------------------

TEST(RealDataPiG, ForcePlateStrikesMatchRecordedEvents) {
  SKIP_IF_ABSENT("PiG_Motion3_FF.c3d");
  const Imported im = Import("PiG_Motion3_FF.c3d", "pig_overground.toml");
  ExpectForcePlateStrikesMatch(im.session, 3);  // three clean steps on plates
}

TEST(RealDataPiG, CopInsidePlatesEventsAlternateAndLegLength) {
  SKIP_IF_ABSENT("PiG_Motion3_FF.c3d");
  const Imported im = Import("PiG_Motion3_FF.c3d", "pig_overground.toml");
  ExpectSingleFootCopInsidePlates(im, "PiG_Motion3_FF.c3d");
  ExpectEventsAlternate(im.session);
  const double l = PendulumLength(im.session, Side::kLeft);
  EXPECT_GT(l, 0.8);
  EXPECT_LT(l, 1.1);
  // The lab's own measured leg length (PROCESSING) in the same range.
  EXPECT_GT(im.session.meta.subject.leg_length_m, 0.8);
  EXPECT_LT(im.session.meta.subject.leg_length_m, 1.1);
}

// --- gaitalytics treadmill ----------------------------------------------------

TEST(RealDataTreadmill, ForcePlateStrikesMatchRecordedEvents) {
  SKIP_IF_ABSENT("gaitalytics_treadmill_events.c3d");
  const Imported im = Import("gaitalytics_treadmill_events.c3d", "gaitalytics_treadmill.toml");
  ExpectForcePlateStrikesMatch(im.session, 4);
}

TEST(RealDataTreadmill, CopInsideBeltsEventsAlternateAndLegLength) {
  SKIP_IF_ABSENT("gaitalytics_treadmill_events.c3d");
  const Imported im = Import("gaitalytics_treadmill_events.c3d", "gaitalytics_treadmill.toml");
  ExpectSingleFootCopInsidePlates(im, "gaitalytics_treadmill_events.c3d");
  ExpectEventsAlternate(im.session);
  for (Side side : {Side::kLeft, Side::kRight}) {
    const double l = PendulumLength(im.session, side);
    EXPECT_GT(l, 0.8) << datasets::ToString(side);
    EXPECT_LT(l, 1.1) << datasets::ToString(side);
  }
}

// --- Moore et al. treadmill CSV ------------------------------------------------

TEST(RealDataMoore, ForcePlateStrikesMatchRecordedEvents) {
  SKIP_IF_ABSENT("moore2013_UnpertPre_data.csv");
  const Imported im = Import("moore2013_UnpertPre_data.csv", "moore2013_treadmill.toml");
  ExpectForcePlateStrikesMatch(im.session, 80);
  ExpectEventsAlternate(im.session);
}

TEST(RealDataMoore, MarkerWalkingSpeedMatchesBeltSpeed) {
  SKIP_IF_ABSENT("moore2013_UnpertPre_data.csv");
  const Imported im = Import("moore2013_UnpertPre_data.csv", "moore2013_treadmill.toml");
  const Session& s = im.session;
  EXPECT_EQ(im.report.speed_source, "median of the belt-speed columns");
  // On a treadmill the foot in mid-stance travels backwards with the belt:
  // AP displacement over the middle half of each stance / its duration.
  std::vector<double> v;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const auto* foot = s.MarkerForRole(side == Side::kLeft ? "LHEE" : "RHEE");
    ASSERT_NE(foot, nullptr);
    const auto hs = Recorded(s, side, EventKind::kFootStrike);
    const auto to = Recorded(s, side, EventKind::kToeOff);
    for (double strike : hs) {
      const auto off = std::upper_bound(to.begin(), to.end(), strike);
      if (off == to.end()) break;
      const double a = strike + 0.25 * (*off - strike), b = strike + 0.75 * (*off - strike);
      const auto ia = static_cast<size_t>(std::lround((a - s.markers.time_s[0]) * s.meta.marker_rate_hz));
      const auto ib = static_cast<size_t>(std::lround((b - s.markers.time_s[0]) * s.meta.marker_rate_hz));
      if (ib >= s.markers.size()) break;
      v.push_back(-(foot->position_m[ib].y - foot->position_m[ia].y) /
                  (s.markers.time_s[ib] - s.markers.time_s[ia]));
    }
  }
  ASSERT_GE(v.size(), 60u);
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  const double marker_speed = v[v.size() / 2];
  EXPECT_NEAR(marker_speed / s.meta.speed_m_per_s, 1.0, kSpeedTolerance)
      << "markers " << marker_speed << " m/s, belts " << s.meta.speed_m_per_s << " m/s";
  // The CoM (through the pelvis roles) to foot distance at strike is a leg.
  const double l = PendulumLength(s, Side::kLeft);
  EXPECT_GT(l, 0.8);
  EXPECT_LT(l, 1.1);
}

// Quasi-stiffness over controlled dorsiflexion (from the plantarflexion peak
// of loading response to the dorsiflexion peak of stance): least-squares
// slope of moment on angle per stride, median over strides, N·m/deg.
double MedianQuasiStiffness(const Session& s, Side side, size_t* strides) {
  const auto hs = Recorded(s, side, EventKind::kFootStrike);
  const auto to = Recorded(s, side, EventKind::kToeOff);
  const auto& log = s.prosthesis;
  std::vector<double> k;
  for (double strike : hs) {
    const auto off = std::upper_bound(to.begin(), to.end(), strike);
    if (off == to.end()) break;
    const auto i0 = static_cast<size_t>(std::lround((strike - log.time_s[0]) * s.meta.prosthesis_rate_hz));
    const auto i1 = static_cast<size_t>(std::lround((*off - log.time_s[0]) * s.meta.prosthesis_rate_hz));
    if (i1 >= log.size() || i1 <= i0 + 10) continue;
    const size_t early = i0 + (i1 - i0) * 3 / 10;
    const size_t a = static_cast<size_t>(
        std::min_element(log.ankle_angle_rad.begin() + static_cast<long>(i0),
                         log.ankle_angle_rad.begin() + static_cast<long>(early)) - log.ankle_angle_rad.begin());
    const size_t b = static_cast<size_t>(
        std::max_element(log.ankle_angle_rad.begin() + static_cast<long>(a),
                         log.ankle_angle_rad.begin() + static_cast<long>(i1)) - log.ankle_angle_rad.begin());
    if (b < a + 5) continue;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(b - a + 1);
    for (size_t i = a; i <= b; ++i) {
      const double x = datasets::units::RadToDeg(log.ankle_angle_rad[i]);
      const double y = log.ankle_moment_nm[i];
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    k.push_back((n * sxy - sx * sy) / (n * sxx - sx * sx));
  }
  *strides = k.size();
  if (k.empty()) return std::nan("");
  std::nth_element(k.begin(), k.begin() + static_cast<long>(k.size() / 2), k.end());
  return k[k.size() / 2];
}

TEST(RealDataMoore, HumanAnkleQuasiStiffnessPerSide) {
  SKIP_IF_ABSENT("moore2013_UnpertPre_data.csv");
  double k[2];
  for (Side side : {Side::kLeft, Side::kRight}) {
    datasets::ImportOptions o;
    o.ankle_side = side;
    const Imported im = Import("moore2013_UnpertPre_data.csv", "moore2013_treadmill.toml", o);
    ASSERT_EQ(im.session.meta.subject.prosthetic_side, side);
    size_t n = 0;
    k[side == Side::kLeft ? 0 : 1] = MedianQuasiStiffness(im.session, side, &n);
    EXPECT_GE(n, 30u);
    // A human ankle in controlled dorsiflexion stiffens by a few N·m per
    // degree (the paper's TC reaches ≈ 5 N·m/deg); a sign or unit error in
    // the import would give a negative slope or one 57× off.
    EXPECT_GT(k[side == Side::kLeft ? 0 : 1], 1.0) << datasets::ToString(side);
    EXPECT_LT(k[side == Side::kLeft ? 0 : 1], 15.0) << datasets::ToString(side);
    // The analysis (filtered signals, force-mat events) finds the same
    // stiffness as this raw, recorded-event computation.
    gait::AnalysisOptions ao = CommandLineOptions();
    ao.stability = false;
    const nlohmann::json an = gait::AnalyzeSession(im.session, ao);
    const auto& cd = an["controlled_dorsiflexion"];
    ASSERT_TRUE(cd["computed"].get<bool>()) << cd.dump();
    EXPECT_EQ(cd["side"], datasets::ToString(side));
    EXPECT_GE(cd["n_stances"].get<size_t>(), 30u);
    EXPECT_NEAR(cd["median_nm_per_deg"].get<double>() / k[side == Side::kLeft ? 0 : 1], 1.0,
                kStiffnessTolerance)
        << datasets::ToString(side) << ": analysis " << cd["median_nm_per_deg"] << ", raw "
        << k[side == Side::kLeft ? 0 : 1];
  }
  // Healthy gait is near symmetric.
  EXPECT_LT(std::max(k[0], k[1]) / std::min(k[0], k[1]), 2.0);
}

TEST(RealDataMoore, LyapunovFromFewerThan150Strides) {
  SKIP_IF_ABSENT("moore2013_UnpertPre_data.csv");
  const Imported im = Import("moore2013_UnpertPre_data.csv", "moore2013_treadmill.toml");
  const Session& s = im.session;
  const auto pelvis = gait::PelvisMarkers([&](const char* r) { return s.MarkerForRole(r); });
  const gait::ComTrack raw = gait::ComFromPelvis(s.markers.time_s, pelvis, 1.0 / s.meta.marker_rate_hz);
  const gait::ComTrack com = gait::FilteredCom(raw, 2, 10.0, s.meta.marker_rate_hz);
  const auto strikes = Recorded(s, Side::kLeft, EventKind::kFootStrike);
  const size_t n_strides = strikes.size() - 1;
  ASSERT_LT(n_strides, 150u);  // the trial is 60 s: the paper's 150 are not there
  gait::LyapunovOptions lo;
  gait::WindowOptions wo;
  const size_t ml = 0;
  const std::vector<double> x =
      gait::NormaliseRun(com.time_s, com.velocity_m_per_s[ml], strikes,
                         static_cast<size_t>(lo.samples_per_stride));
  ASSERT_EQ(x.size(), n_strides * static_cast<size_t>(lo.samples_per_stride));
  const gait::WindowedLyapunov w = gait::ComputeWindowedLyapunov(x, n_strides, lo, wo);
  // Reduced, never padded: one window no longer than the strides available,
  // and the result says so.
  EXPECT_LE(w.window_strides, n_strides);
  EXPECT_LT(w.window_strides, 150u);
  EXPECT_FALSE(w.reduction.empty());
  ASSERT_FALSE(w.windows.empty());
  // Local divergence: positive short-term exponent, smaller long-term one.
  EXPECT_GT(w.lambda_s.mean, 0.0);
  EXPECT_LT(w.lambda_l.mean, w.lambda_s.mean);
  std::printf("Moore ML CoM velocity: %zu strides (fewer than 150), window %zu strides, "
              "lambda_S = %.3f /stride, lambda_L = %.3f /stride; %s\n",
              n_strides, w.window_strides, w.lambda_s.mean, w.lambda_l.mean, w.reduction.c_str());
}


// The library pipeline (gait/analysis.h + gait/stability.h) on the imported
// Moore session: l, CoM/XcoM and MOS per step, Lyapunov with the reduction
// to the strides the 60 s trial holds.
TEST(RealDataMoore, StabilityMeasuresPerStep) {
  SKIP_IF_ABSENT("moore2013_UnpertPre_data.csv");
  const Imported im = Import("moore2013_UnpertPre_data.csv", "moore2013_treadmill.toml");
  gait::AnalysisOptions options;
  options.events = gait::EventMethod::kForceMat;
  options.strides.drop_first = 0;  // 60 s: every stride counts
  const gait::SessionAnalysis analysis = gait::RunAnalysis(im.session, options);
  EXPECT_GE(analysis.report[0].kept, 30u);
  EXPECT_LT(analysis.report[0].kept, 150u);
  const gait::StabilityResult st = gait::ComputeStability(analysis);
  ASSERT_TRUE(st.l_m.has_value()) << st.com_error;
  EXPECT_GT(*st.l_m, 0.8);
  EXPECT_LT(*st.l_m, 1.1);
  // The recording's right-belt CoP column is not under the right foot (see
  // the map): the import drops nearly all of it and says so; MOS per step is
  // checked on the left side, whose CoP is clean.
  bool right_dropped = false;
  for (const auto& note : im.report.notes) {
    right_dropped |= note.rfind("right CoP: ", 0) == 0 && note.find(" dropped") != std::string::npos;
  }
  EXPECT_TRUE(right_dropped);
  size_t right_loaded = 0;
  for (double v : im.session.cop.right.cop_ml_m) right_loaded += !std::isnan(v);
  EXPECT_LT(right_loaded, im.session.cop.size() / 20);
  for (int side = 0; side < 1; ++side) {
    ASSERT_TRUE(st.mos[static_cast<size_t>(side)].has_value()) << st.mos_error;
    const auto& m = *st.mos[static_cast<size_t>(side)];
    EXPECT_GE(m.ml_m.size(), 30u);
    for (size_t k = 0; k < m.ml_m.size(); ++k) {
      // ML margin: a distance within the base of support's reach (< 0.25 m);
      // AP margin: the CoP ranges over the foot ahead of and behind the
      // XcoM, so it is positive and below a step length.
      EXPECT_GE(m.ml_m[k], 0.0);
      EXPECT_LT(m.ml_m[k], 0.25);
      EXPECT_GT(m.ap_m[k], 0.0);
      EXPECT_LT(m.ap_m[k], 1.0);
    }
  }
  // Lyapunov: every direction computed from the strides there are, the
  // reduction stated.
  for (size_t d = 0; d < 3; ++d) {
    const auto& ly = st.lyapunov[d];
    ASSERT_TRUE(ly.result.has_value()) << gait::kDirectionNames[d] << ": " << ly.error << st.lyapunov_error;
    EXPECT_LT(ly.result->window_strides, 150u);
    EXPECT_LE(ly.result->window_strides, ly.result->n_strides);
    EXPECT_FALSE(ly.result->reduction.empty());
    EXPECT_GT(ly.result->lambda_s.mean, ly.result->lambda_l.mean);
    std::printf("Moore %s: %zu strides (< 150: %s), lambda_S %.3f, lambda_L %.3f /stride\n",
                gait::kDirectionNames[d], ly.result->n_strides, ly.result->reduction.c_str(),
                ly.result->lambda_s.mean, ly.result->lambda_l.mean);
  }
}

// --- The analysis as `ankletune analyze` runs it --------------------------------

// app/cmd_analyze.cpp's defaults.
gait::AnalysisOptions CommandLineOptions() {
  gait::AnalysisOptions o;
  o.strides.drop_first_auto = true;
  o.allow_short_trial = true;
  return o;
}

// Session (ML, AP, VT) plates from the C3D.
std::vector<datasets::ForcePlateGeometry> SessionPlates(const Imported& im, const char* file) {
  auto plates = datasets::ReadForcePlateGeometry(datasets::c3d::ReadC3d(Real(file)));
  for (auto& p : plates) {
    for (auto& corner : p.corners_m) corner = ToSession(corner, im.report.axes);
  }
  return plates;
}

bool OnAPlate(const std::vector<datasets::ForcePlateGeometry>& plates, double ml_m, double ap_m) {
  for (const auto& p : plates) {
    if (p.Contains(datasets::Vec3{ml_m, ap_m, p.Centre().z})) return true;
  }
  return false;
}

// A plainer margin of one contact: raw pelvis centroid (eq. 1), central
// difference velocity, XcoM = p + v·√(l/g), the imported CoP on the point
// clock, min / max over [strike, toe-off] (eqs. 7-8).
struct PlainMargins {
  double ml_m = std::nan(""), ap_m = std::nan("");
  double com_at_strike_m[2] = {std::nan(""), std::nan("")};
};
PlainMargins PlainContactMargins(const Session& s, Side side, double l_m, double strike_s,
                                 double toe_off_s) {
  PlainMargins out;
  const auto& t = s.markers.time_s;
  EXPECT_EQ(s.cop.time_s.size(), t.size());
  std::array<const datasets::MarkerTrajectory*, 4> pelvis{};
  for (size_t m = 0; m < 4; ++m) pelvis[m] = s.MarkerForRole(gait::kPelvisRoles[m]);
  auto com = [&](size_t i, int axis) {
    double sum = 0.0;
    for (const auto* p : pelvis) sum += axis == 0 ? p->position_m[i].x : p->position_m[i].y;
    return sum / 4.0;
  };
  const double tau_s = std::sqrt(l_m / datasets::units::kGravity_m_per_s2);
  const auto& foot = side == Side::kLeft ? s.cop.left : s.cop.right;
  double ml = 1e9, ap = -1.0;
  for (size_t i = 1; i + 1 < t.size(); ++i) {
    if (t[i] < strike_s - 1e-9 || t[i] > toe_off_s + 1e-9) continue;
    if (std::isnan(out.com_at_strike_m[0])) {
      out.com_at_strike_m[0] = com(i, 0);
      out.com_at_strike_m[1] = com(i, 1);
    }
    if (std::isnan(foot.cop_ml_m[i])) continue;
    double x[2];
    for (int axis = 0; axis < 2; ++axis) {
      const double v = (com(i + 1, axis) - com(i - 1, axis)) / (t[i + 1] - t[i - 1]);
      x[axis] = com(i, axis) + v * tau_s;
    }
    ml = std::min(ml, std::fabs(foot.cop_ml_m[i] - x[0]));
    ap = std::max(ap, std::fabs(foot.cop_ap_m[i] - x[1]));
  }
  if (ap >= 0.0) {
    out.ml_m = ml;
    out.ap_m = ap;
  }
  return out;
}

// The overground trial has one stride on the plates: no stride-based
// measures, but l and CoM / XcoM / MOS for each of its three plate contacts.
TEST(RealDataPiG, ShortTrialGivesMarginsPerStep) {
  SKIP_IF_ABSENT("PiG_Motion3_FF.c3d");
  const Imported im = Import("PiG_Motion3_FF.c3d", "pig_overground.toml");
  const Session& s = im.session;
  const nlohmann::json an = gait::AnalyzeSession(s, CommandLineOptions());
  ASSERT_TRUE(an.contains("short_trial")) << an["warnings"].dump();
  EXPECT_FALSE(an["quasi_stiffness"]["computed"].get<bool>());
  EXPECT_EQ(an["lyapunov"]["error"].get<std::string>().rfind("not available", 0), 0u);
  EXPECT_FALSE(an.contains("mean_curves"));

  const double l = an["com"]["l_m"].get<double>();
  EXPECT_GT(l, 0.8);
  EXPECT_LT(l, 1.1);

  const auto plates = SessionPlates(im, "PiG_Motion3_FF.c3d");
  size_t with_margins = 0;
  for (const auto& c : an["steps"]["contacts"]) {
    if (!c.contains("mos_ml_mm")) continue;
    ++with_margins;
    const Side side = c["side"] == "left" ? Side::kLeft : Side::kRight;
    const double ml_m = datasets::units::MmToM(c["mos_ml_mm"].get<double>());
    const double ap_m = datasets::units::MmToM(c["mos_ap_mm"].get<double>());
    // ML: the XcoM passes medial of the stance foot's CoP, closer than a
    // step width; AP: overground the XcoM runs v·√(l/g) ≈ 0.4 m ahead of the
    // CoM, so over a stance the gap reaches foot length + that, below 1 m.
    EXPECT_GT(ml_m, 0.0);
    EXPECT_LT(ml_m, 0.2);
    EXPECT_GT(ap_m, 0.1);
    EXPECT_LT(ap_m, 1.0);
    // The CoP at the strike is on a plate.
    EXPECT_TRUE(OnAPlate(plates, datasets::units::MmToM(c["cop_mm"][0].get<double>()),
                         datasets::units::MmToM(c["cop_mm"][1].get<double>())))
        << c.dump();
    // The recorded strike and toe-off of this contact bound the reference.
    const auto hs = Recorded(s, side, EventKind::kFootStrike);
    const auto to = Recorded(s, side, EventKind::kToeOff);
    const double strike = c["strike_s"].get<double>();
    ASSERT_LE(Nearest(hs, strike), kFrameTolerance / s.meta.marker_rate_hz + 1e-9);
    const auto off = std::upper_bound(to.begin(), to.end(), strike);
    ASSERT_NE(off, to.end());
    const PlainMargins ref = PlainContactMargins(s, side, l, strike, *off);
    EXPECT_NEAR(ml_m, ref.ml_m, kMosMlTolerance_m) << c.dump();
    EXPECT_NEAR(ap_m, ref.ap_m, kMosApTolerance_m) << c.dump();
    EXPECT_NEAR(datasets::units::MmToM(c["com_mm"][0].get<double>()), ref.com_at_strike_m[0], kComTolerance_m);
    EXPECT_NEAR(datasets::units::MmToM(c["com_mm"][1].get<double>()), ref.com_at_strike_m[1], kComTolerance_m);
    // XcoM ahead of the CoM in the walking direction (+AP), by v·√(l/g).
    EXPECT_GT(c["xcom_mm"][1].get<double>() - c["com_mm"][1].get<double>(),
              1e3 * 0.5 * s.meta.speed_m_per_s * std::sqrt(l / datasets::units::kGravity_m_per_s2));
  }
  EXPECT_EQ(with_margins, 3u);  // the three clean steps on the plates
  EXPECT_EQ(an["mos"]["left"]["n_cycles"].get<size_t>() + an["mos"]["right"]["n_cycles"].get<size_t>(), 3u);
}

// The right foot's one plate contact: MOS_AP 685.42 mm (the issue's
// reference, an independent computation of eqs. 7-10). The CoP clock starts
// at an empty 7.24 s row; on it, a grid time a rounding step past the 9.04 s
// stamp used to interpolate toward the empty sample after it, lose a loaded
// sample and read 681.18 mm. Without that first row the grid starts at
// 7.25 s and never straddled a stamp: both clocks must give the same margin.
TEST(RealDataPiG, RightMosApIsExactOnEitherCopClock) {
  SKIP_IF_ABSENT("PiG_Motion3_FF.c3d");
  const Imported im = Import("PiG_Motion3_FF.c3d", "pig_overground.toml");
  ASSERT_TRUE(std::isnan(im.session.cop.right.force_vt_n.front()) ||
              im.session.cop.right.force_vt_n.front() == 0.0);
  const nlohmann::json an = gait::AnalyzeSession(im.session, CommandLineOptions());
  const double ap_mm = an["mos"]["right"]["ap_mm"]["mean"].get<double>();
  EXPECT_NEAR(ap_mm, 685.42, 0.05);

  Session trimmed = im.session;
  datasets::CopTrack& c = trimmed.cop;
  c.time_s.erase(c.time_s.begin());
  for (datasets::FootCop* f : {&c.left, &c.right}) {
    f->cop_ml_m.erase(f->cop_ml_m.begin());
    f->cop_ap_m.erase(f->cop_ap_m.begin());
    f->force_vt_n.erase(f->force_vt_n.begin());
  }
  const nlohmann::json an2 = gait::AnalyzeSession(trimmed, CommandLineOptions());
  EXPECT_NEAR(an2["mos"]["right"]["ap_mm"]["mean"].get<double>(), ap_mm, 0.01);
}

// --events recorded: the treadmill file's 43 recorded events (its C3D EVENT
// group, counted here from the file) drive the analysis as they are.
TEST(RealDataTreadmill, RecordedEventsDriveTheAnalysis) {
  SKIP_IF_ABSENT("gaitalytics_treadmill_events.c3d");
  const datasets::c3d::File f = datasets::c3d::ReadC3d(Real("gaitalytics_treadmill_events.c3d"));
  ASSERT_EQ(f.events.size(), 43u);
  const Imported im = Import("gaitalytics_treadmill_events.c3d", "gaitalytics_treadmill.toml");
  gait::AnalysisOptions o = CommandLineOptions();
  o.events = gait::EventMethod::kRecorded;
  const nlohmann::json an = gait::AnalyzeSession(im.session, o);
  EXPECT_EQ(an["events"]["method"], "recorded");
  size_t n = 0;
  for (const char* side : {"left", "right"}) {
    n += an["events"]["foot_strikes"][side].size() + an["events"]["toe_offs"][side].size();
  }
  EXPECT_EQ(n, 43u);
  EXPECT_EQ(an["events"]["foot_strikes"]["left"][0].get<double>(),
            gait::FromRecorded(im.session.recorded_events).foot_strike_s[0][0]);
}

// Hof's treadmill form on the treadmill file (--mos-ap treadmill, or
// session.toml mos_ap = "treadmill"): at every contact the XcoM_AP at the
// strike lies v_belt·√(l/g) further ahead than in the paper's form (by hand,
// from the session's speed and the analysis' own l), and the AP margins
// grow towards the overground ones.
TEST(RealDataTreadmill, HofTreadmillMosApAddsTheBeltSpeed) {
  SKIP_IF_ABSENT("gaitalytics_treadmill_events.c3d");
  Imported im = Import("gaitalytics_treadmill_events.c3d", "gaitalytics_treadmill.toml");
  const nlohmann::json paper = gait::AnalyzeSession(im.session, CommandLineOptions());
  EXPECT_EQ(paper["mos"]["ap_form"], "paper");
  im.session.meta.mos_ap = "treadmill";  // the map / session.toml key
  const nlohmann::json hof = gait::AnalyzeSession(im.session, CommandLineOptions());
  EXPECT_EQ(hof["mos"]["ap_form"], "treadmill");
  gait::AnalysisOptions o = CommandLineOptions();
  o.xcom_ap_form = gait::XcomApForm::kPaper;  // the flag overrides the session
  EXPECT_EQ(gait::AnalyzeSession(im.session, o)["mos"]["ap_form"], "paper");

  const double l = paper["com"]["l_m"].get<double>();
  const double lead_mm = 1e3 * im.session.meta.speed_m_per_s *
                         std::sqrt(l / datasets::units::kGravity_m_per_s2);
  const auto& a = paper["steps"]["contacts"];
  const auto& b = hof["steps"]["contacts"];
  ASSERT_EQ(a.size(), b.size());
  size_t compared = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].contains("mos_ap_mm")) continue;
    EXPECT_NEAR(b[i]["xcom_mm"][1].get<double>() - a[i]["xcom_mm"][1].get<double>(), lead_mm, 1e-6);
    EXPECT_DOUBLE_EQ(b[i]["mos_ml_mm"].get<double>(), a[i]["mos_ml_mm"].get<double>());
    EXPECT_GT(b[i]["mos_ap_mm"].get<double>(), a[i]["mos_ap_mm"].get<double>());
    ++compared;
  }
  EXPECT_GE(compared, 15u);
  for (const char* side : {"left", "right"}) {
    EXPECT_GT(hof["mos"][side]["ap_mm"]["mean"].get<double>(), 400.0) << side;
    EXPECT_LT(paper["mos"][side]["ap_mm"]["mean"].get<double>(), 300.0) << side;
  }
}

// Marker-method strikes: each one near a recorded strike of its foot.
size_t ExpectMarkerStrikesNearRecorded(const Session& s) {
  const gait::GaitEvents ev = gait::DetectEvents(s, gait::EventMethod::kMarkers);
  size_t checked = 0;
  for (int side = 0; side < 2; ++side) {
    const auto rec = Recorded(s, side == 0 ? Side::kLeft : Side::kRight, EventKind::kFootStrike);
    for (double t : ev.foot_strike_s[side]) {
      EXPECT_LE(Nearest(rec, t), kMarkerFrameTolerance / s.meta.marker_rate_hz) << side << " " << t;
      ++checked;
    }
  }
  return checked;
}

TEST(RealDataPiG, MarkerStrikesNearRecordedEvents) {
  SKIP_IF_ABSENT("PiG_Motion3_FF.c3d");
  EXPECT_GE(ExpectMarkerStrikesNearRecorded(Import("PiG_Motion3_FF.c3d", "pig_overground.toml").session), 4u);
}

TEST(RealDataTreadmill, MarkerStrikesNearRecordedEvents) {
  SKIP_IF_ABSENT("gaitalytics_treadmill_events.c3d");
  const Imported im = Import("gaitalytics_treadmill_events.c3d", "gaitalytics_treadmill.toml");
  EXPECT_GE(ExpectMarkerStrikesNearRecorded(im.session), 16u);  // 12 s, ~10 strikes a foot
}

// Feet crossing the belts leave the force mat few strikes: the analysis
// takes the markers' events, says so, and still finds l and the margins of
// the contacts. The import splits the belts' CoP by foot (both feet touch 8
// of the 22 belt contacts): 17 of the 19 contacts keep margins (4 when such
// contacts were left out whole); the two without lose their strike to the
// double support on one belt, which cannot be split.
TEST(RealDataTreadmill, AnalysisFallsBackToMarkerEvents) {
  SKIP_IF_ABSENT("gaitalytics_treadmill_events.c3d");
  const Imported im = Import("gaitalytics_treadmill_events.c3d", "gaitalytics_treadmill.toml");
  const nlohmann::json an = gait::AnalyzeSession(im.session, CommandLineOptions());
  EXPECT_EQ(an["events"]["method"], "markers");
  EXPECT_NE(an["events"]["method_note"].get<std::string>().find("force mat"), std::string::npos);
  const double l = an["com"]["l_m"].get<double>();
  EXPECT_GT(l, 0.8);
  EXPECT_LT(l, 1.1);
  const auto plates = SessionPlates(im, "gaitalytics_treadmill_events.c3d");
  size_t with_margins = 0;
  for (const auto& c : an["steps"]["contacts"]) {
    if (!c.contains("mos_ml_mm")) continue;
    ++with_margins;
    EXPECT_GT(c["mos_ml_mm"].get<double>(), 0.0);
    EXPECT_LT(c["mos_ml_mm"].get<double>(), 200.0);
    // On a treadmill the CoM stays put: XcoM ≈ CoM, and the AP margin is
    // about half a foot plus the CoM's sway, the paper's 140-300 mm range.
    EXPECT_GT(c["mos_ap_mm"].get<double>(), 100.0);
    EXPECT_LT(c["mos_ap_mm"].get<double>(), 400.0);
    EXPECT_TRUE(OnAPlate(plates, datasets::units::MmToM(c["cop_mm"][0].get<double>()),
                         datasets::units::MmToM(c["cop_mm"][1].get<double>())))
        << c.dump();
  }
  EXPECT_GE(with_margins, 15u);
}

// The 60 s Moore trial with the command's defaults: no strides dropped (25
// would leave 18), Lyapunov exponents from one reduced window with the note,
// and the right side's unusable CoP stated instead of margins.
TEST(RealDataMoore, DefaultAnalysisStatesTheReductions) {
  SKIP_IF_ABSENT("moore2013_UnpertPre_data.csv");
  const Imported im = Import("moore2013_UnpertPre_data.csv", "moore2013_treadmill.toml");
  const Session& s = im.session;
  const nlohmann::json an = gait::AnalyzeSession(s, CommandLineOptions());
  EXPECT_FALSE(an.contains("short_trial"));
  const auto& left = an["strides"]["summary"]["left"];
  EXPECT_EQ(left["dropped_first"].get<size_t>(), 0u);
  const size_t recorded = Recorded(s, Side::kLeft, EventKind::kFootStrike).size();
  EXPECT_GE(left["kept"].get<size_t>() + 2, recorded - 1);  // all but edge strides
  EXPECT_NE(left["drop_note"].get<std::string>().find("0 of"), std::string::npos);

  const auto& ly = an["lyapunov"];
  const size_t n = ly["strides"].get<size_t>();
  EXPECT_LT(n, 150u);
  EXPECT_GE(n, 30u);
  EXPECT_NE(ly["note"].get<std::string>().find("fewer strides than 150"), std::string::npos);
  for (const char* d : {"ml", "ap", "vt"}) {
    ASSERT_TRUE(ly[d].contains("lambda_s")) << d << ": " << ly[d].dump();
    EXPECT_EQ(ly[d]["window_strides"].get<size_t>(), n) << d;  // reduced, not padded
    EXPECT_EQ(ly[d]["n_windows"].get<size_t>(), 1u) << d;
    EXPECT_GT(ly[d]["lambda_s"]["mean"].get<double>(), ly[d]["lambda_l"]["mean"].get<double>()) << d;
  }

  // Right: the import dropped ~99 % of the right CoP; no margins, a note.
  EXPECT_EQ(an["mos"]["right"]["n_cycles"].get<size_t>(), 0u);
  EXPECT_NE(an["mos"]["right"]["note"].get<std::string>().find("no right-side margins"), std::string::npos);
  EXPECT_LT(an["steps"]["right"]["cop_stance_coverage"].get<double>(), 0.05);
  // Left: clean, margins for (nearly) every stride.
  EXPECT_GT(an["steps"]["left"]["cop_stance_coverage"].get<double>(), 0.8);
  EXPECT_GE(an["mos"]["left"]["n_cycles"].get<size_t>(), n - 2);
  EXPECT_FALSE(an["mos"]["left"].contains("note"));
}

}  // namespace
}  // namespace ankletune
