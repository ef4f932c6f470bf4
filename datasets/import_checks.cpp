// Plausibility checks and time-stamp gaps of an import (import_detail.h).
//
// Each check compares a physical quantity of the recording with the range a
// walking adult spans; a value 1000 times off names the unit mistake that
// explains it, because that is the mistake a lab makes when writing a map.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "datasets/import_detail.h"
#include "datasets/input_error.h"

namespace ankletune::datasets::import_detail {
namespace {

constexpr double kMinRate_hz = 10.0, kMaxRate_hz = 10000.0;
constexpr double kMinLeg_m = 0.4, kMaxLeg_m = 1.4;           // pelvis centroid above the heel
constexpr double kMinFoot_m = 0.05, kMaxFoot_m = 0.4;         // heel to toe marker
constexpr double kMaxSpeed_m_per_s = 3.0;
constexpr double kGapSteps = 1.5;                             // a step this long is a gap
constexpr size_t kListedGaps = 5;

std::string Num(double v, int decimals) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(decimals);
  o << v;
  return o.str();
}

// Refuses `value` outside [lo, hi] (unit `unit`), naming the mistake that a
// factor of 1000 explains.
void Check(const std::string& file, const std::string& what, double value, double lo, double hi,
           const std::string& unit, const std::string& if_too_big, const std::string& if_too_small) {
  if (!std::isfinite(value) || (value >= lo && value <= hi)) return;
  std::string hint;
  if (value > hi && value / 1000.0 >= lo && value / 1000.0 <= hi) hint = if_too_big;
  if (value < lo && value * 1000.0 >= lo && value * 1000.0 <= hi) hint = if_too_small;
  throw InputError(file + ": " + what + " " + Num(value, 3) + " " + unit + ", expected " +
                   Num(lo, 2) + ".." + Num(hi, 2) + " " + unit + " for human walking" +
                   (hint.empty() ? std::string("; check the map's units") : "; " + hint));
}

const char kMmAsM[] =
    "1000 times too large: are the columns in mm but declared unit = \"m\" in the map?";
const char kMAsMm[] =
    "1000 times too small: are the columns in m but declared unit = \"mm\" in the map?";

}  // namespace

void CheckPlausible(const Session& s, const std::string& file) {
  const RoleMap& roles = s.meta.marker_map;
  Check(file, "marker sampling rate", s.meta.marker_rate_hz, kMinRate_hz, kMaxRate_hz, "Hz",
        "the time column looks like s declared time_unit = \"ms\"",
        "the time column looks like ms: set [csv] time_unit = \"ms\" in the map");
  const MarkerSet& m = s.markers;
  // Leg: median height of the pelvis centroid above the heels.
  std::vector<double> leg, foot[2];
  const char* heels[2] = {"LHEE", "RHEE"};
  const char* toes[2] = {"LTOE", "RTOE"};
  for (int f = 0; f < 2; ++f) {
    const MarkerTrajectory* heel = RoleMarker(m, roles, heels[f]);
    const MarkerTrajectory* toe = RoleMarker(m, roles, toes[f]);
    if (!heel) continue;
    for (size_t i = 0; i < m.size(); ++i) {
      const Vec3 p = PelvisCentroid(m, roles, i);
      const Vec3& h = heel->position_m[i];
      if (Valid(p) && Valid(h) && roles.count("LASI")) leg.push_back(p.z - h.z);
      if (toe && toe != heel && Valid(h) && Valid(toe->position_m[i])) {
        const Vec3& t = toe->position_m[i];
        foot[f].push_back(std::hypot(t.x - h.x, t.y - h.y, t.z - h.z));
      }
    }
  }
  Check(file, "pelvis height above the heels (median)", Median(leg), kMinLeg_m, kMaxLeg_m, "m",
        kMmAsM, kMAsMm);
  for (int f = 0; f < 2; ++f) {
    Check(file, std::string(heels[f]) + "-" + toes[f] + " marker distance (median)",
          Median(foot[f]), kMinFoot_m, kMaxFoot_m, "m", kMmAsM, kMAsMm);
  }
  Check(file, "walking speed", s.meta.speed_m_per_s, 0.0, kMaxSpeed_m_per_s, "m/s",
        std::string(kMmAsM) + " (or the time column in ms declared s)", "");
}

void ReportTimeGaps(const std::vector<double>& t, const std::string& what, ImportReport* report) {
  if (t.size() < 3) return;
  std::vector<double> dt(t.size() - 1);
  for (size_t i = 0; i + 1 < t.size(); ++i) dt[i] = t[i + 1] - t[i];
  const double step = Median(dt);
  std::vector<size_t> gaps;
  double longest = 0.0;
  for (size_t i = 0; i < dt.size(); ++i) {
    if (dt[i] > kGapSteps * step) {
      gaps.push_back(i);
      longest = std::max(longest, dt[i]);
    }
  }
  if (gaps.empty()) return;
  std::ostringstream o;
  o << what << ": " << gaps.size() << " time-stamp gap" << (gaps.size() > 1 ? "s" : "")
    << " longer than " << kGapSteps << " steps of " << Num(1e3 * step, 1) << " ms, up to "
    << Num(1e3 * longest, 0) << " ms (kept as recorded; resampling interpolates across them):";
  for (size_t k = 0; k < gaps.size() && k < kListedGaps; ++k) {
    o << (k ? ", " : " ") << Num(t[gaps[k]], 3) << " s +" << Num(1e3 * dt[gaps[k]], 0) << " ms";
  }
  if (gaps.size() > kListedGaps) o << ", ...";
  report->notes.push_back(o.str());
  report->time_gaps = gaps.size();
  report->longest_time_gap_s = longest;
}

}  // namespace ankletune::datasets::import_detail
