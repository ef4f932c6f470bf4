#include "tuning/fresh_seed_stats.h"

#include "tuning/tuning_seeds.h"

#include <boost/math/distributions/students_t.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>

namespace ankletune::tuning {

MeanSe MeanAndStandardError(const std::vector<double>& v) {
  if (v.empty()) throw std::invalid_argument("mean and standard error of no values");
  MeanSe r;
  r.n = static_cast<int>(v.size());
  double sum = 0.0;
  for (double x : v) sum += x;
  r.mean = sum / r.n;
  if (r.n < 2) {
    r.se = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  double ss = 0.0;
  for (double x : v) ss += (x - r.mean) * (x - r.mean);
  r.se = std::sqrt(ss / (r.n - 1) / r.n);
  return r;
}

PairedDifference PairedTTest(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.empty()) {
    throw std::invalid_argument("paired t-test: samples must be non-empty and of equal size");
  }
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  const MeanSe m = MeanAndStandardError(d);
  PairedDifference r;
  r.mean = m.mean;
  r.se = m.se;
  r.n = m.n;
  if (r.n < 2) {
    r.t = r.p = std::numeric_limits<double>::quiet_NaN();
  } else if (r.se == 0.0) {
    r.t = r.mean == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), r.mean);
    r.p = r.mean == 0.0 ? 1.0 : 0.0;
  } else {
    r.t = r.mean / r.se;
    const boost::math::students_t dist(r.n - 1);
    r.p = 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(r.t)));
  }
  return r;
}

std::string DescribeDifference(const std::string& reference, const PairedDifference& d) {
  char p[32], buf[192];
  if (!(d.p >= 0.01)) {
    std::snprintf(p, sizeof p, "%.1e", d.p);
  } else {
    std::snprintf(p, sizeof p, "%.2f", d.p);
  }
  const char* verb = d.mean < 0 ? "beats" : d.mean > 0 ? "loses to" : "ties";
  std::snprintf(buf, sizeof buf, "%s %s by %.3f ± %.3f (p = %s, %d seeds)", verb,
                reference.c_str(), std::fabs(d.mean), d.se, p, d.n);
  return buf;
}

std::vector<uint64_t> DrawFreshSeeds(uint64_t key, int count) {
  std::vector<uint64_t> out;
  std::set<uint64_t> seen;
  uint64_t state = key;
  while (static_cast<int>(out.size()) < count) {
    // Halved so that sim seeds stay within int64 for every consumer.
    const uint64_t z = SplitMix64Next(state) >> 1;
    if (z >= kTuningSeedLow && z < kTuningSeedLow + kTuningSeedSpan) continue;
    if (seen.insert(z).second) out.push_back(z);
  }
  return out;
}

namespace {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json FreshSeedStatisticsJson(
    const std::vector<std::pair<std::string, std::vector<double>>>& per_seed_costs) {
  using nlohmann::json;
  json out;
  out["test"] = "paired t-test, two-sided, over the common fresh seeds";
  out["cost"] = json::object();
  out["tuned_minus"] = json::object();
  out["summary"] = json::array();
  if (per_seed_costs.empty()) return out;
  const auto& tuned = per_seed_costs.front().second;
  for (const auto& [name, costs] : per_seed_costs) {
    const MeanSe m = MeanAndStandardError(costs);
    out["cost"][name] = {{"mean", Number(m.mean)}, {"se", Number(m.se)}, {"n", m.n},
                         {"per_seed", costs}};
    if (&costs == &tuned) continue;
    const PairedDifference d = PairedTTest(tuned, costs);
    out["tuned_minus"][name] = {{"mean", Number(d.mean)}, {"se", Number(d.se)},
                                {"t", Number(d.t)},       {"p", Number(d.p)},
                                {"n", d.n}};
    std::string label = name;
    for (char& c : label) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    out["summary"].push_back(DescribeDifference(label, d));
  }
  return out;
}

}  // namespace ankletune::tuning
