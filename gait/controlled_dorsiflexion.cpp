#include "gait/controlled_dorsiflexion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ankletune_version.h"
#include "datasets/input_error.h"
#include "datasets/units.h"
#include "gait/com.h"
#include "gait/lyapunov.h"
#include "gait/mos.h"
#include "gait/signal.h"
#include "gait/stability.h"
#include "gait/statistics.h"
#include "gait/analysis_json.h"

namespace ankletune::gait {

using analysis_json::Num;
using analysis_json::Nums;
using analysis_json::SideName;
using datasets::InputError;
using datasets::units::kDegPerRad;
using nlohmann::json;

namespace {
constexpr double kLoadingResponseFraction = 0.3;
constexpr size_t kMinPhaseSamples = 5;
}  // namespace

json ControlledDorsiflexionJson(const PreprocessedSession& pre,
                                const std::vector<std::pair<double, double>>& stances,
                                const std::string& basis, int side) {
  const auto& t = pre.prosthesis_time_s;
  std::vector<double> k, start_pct, end_pct;
  size_t skipped = 0;
  for (const auto& [strike_s, toe_off_s] : stances) {
    // The stance's samples [i0, i1), its two events' own samples included
    // when an event lands on a stamp up to a rounding step away.
    const size_t i0 = FirstSampleAtOrAfter(t, strike_s), i1 = FirstSampleAfter(t, toe_off_s);
    if (i1 <= i0 + 2 * kMinPhaseSamples) {
      ++skipped;
      continue;
    }
    const size_t early = i0 + std::max<size_t>(1, static_cast<size_t>(kLoadingResponseFraction * static_cast<double>(i1 - i0)));
    size_t a = i0, b = i0;
    for (size_t i = i0; i < early; ++i) a = pre.ankle_angle_rad[i] < pre.ankle_angle_rad[a] ? i : a;
    b = a;
    for (size_t i = a; i < i1; ++i) b = pre.ankle_angle_rad[i] > pre.ankle_angle_rad[b] ? i : b;
    std::vector<double> x, y;
    for (size_t i = a; i <= b && i < i1; ++i) {
      if (!std::isfinite(pre.ankle_angle_rad[i]) || !std::isfinite(pre.ankle_moment_nm[i])) continue;
      x.push_back(pre.ankle_angle_rad[i] * kDegPerRad);
      y.push_back(pre.ankle_moment_nm[i]);
    }
    if (x.size() < kMinPhaseSamples || b < a + kMinPhaseSamples) {
      ++skipped;
      continue;
    }
    k.push_back(LeastSquaresSlope(x, y));
    const double stance = toe_off_s - strike_s;
    start_pct.push_back(100.0 * (t[a] - strike_s) / stance);
    end_pct.push_back(100.0 * (t[b] - strike_s) / stance);
  }
  json j;
  j["side"] = SideName(side);
  j["basis"] = basis;
  j["method"] = "least-squares slope of moment on angle from the plantarflexion peak in the first 30 % "
                "of stance to the dorsiflexion peak before toe-off, per stance";
  j["units"] = "N·m/deg";
  j["n_stances"] = k.size();
  j["skipped"] = skipped;
  if (k.empty()) {
    j["computed"] = false;
    j["reason"] = "no stance with a controlled-dorsiflexion phase of at least " +
                  std::to_string(kMinPhaseSamples) + " samples";
    return j;
  }
  std::vector<double> sorted = k;
  std::sort(sorted.begin(), sorted.end());
  const auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(sorted.size() - 1);
    const size_t i = static_cast<size_t>(pos);
    const double w = pos - static_cast<double>(i);
    return i + 1 < sorted.size() ? sorted[i] * (1.0 - w) + sorted[i + 1] * w : sorted[i];
  };
  const MeanSd m = ComputeMeanSd(k, "controlled-dorsiflexion quasi-stiffness");
  j["computed"] = true;
  j["median_nm_per_deg"] = quantile(0.5);
  j["iqr_nm_per_deg"] = {quantile(0.25), quantile(0.75)};
  j["mean_nm_per_deg"] = m.mean;
  j["sd_nm_per_deg"] = m.sd;
  j["per_stance_nm_per_deg"] = k;
  j["phase_start_pct_of_stance"] = ComputeMeanSd(start_pct, "phase start").mean;
  j["phase_end_pct_of_stance"] = ComputeMeanSd(end_pct, "phase end").mean;
  return j;
}

}  // namespace ankletune::gait
