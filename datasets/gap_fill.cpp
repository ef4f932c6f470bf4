#include "datasets/gap_fill.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ankletune::datasets {
namespace {

bool Missing(const Vec3& p) { return std::isnan(p.x) || std::isnan(p.y) || std::isnan(p.z); }

// Lagrange polynomial through (ts[i], vs[i]) evaluated at t.
double Lagrange(const double* ts, const double* vs, size_t n, double t) {
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    double w = 1.0;
    for (size_t j = 0; j < n; ++j) {
      if (j != i) w *= (t - ts[j]) / (ts[i] - ts[j]);
    }
    sum += w * vs[i];
  }
  return sum;
}

// Runs of frames where missing(i) holds.
template <typename MissingFn>
std::vector<MarkerGap> Runs(size_t n, const std::vector<double>& time_s,
                            const std::string& name, MissingFn missing) {
  std::vector<MarkerGap> gaps;
  size_t i = 0;
  while (i < n) {
    if (!missing(i)) {
      ++i;
      continue;
    }
    const size_t start = i;
    while (i < n && missing(i)) ++i;
    MarkerGap g;
    g.marker = name;
    g.start_frame = start;
    g.length_frames = i - start;
    g.start_time_s = time_s[start];
    gaps.push_back(g);
  }
  return gaps;
}

// The recorded frames used to interpolate across `gap`: up to two on each
// side, nearest first, skipping other gaps but looking no further than
// `window` frames from the gap so a far sample never shapes the fill.
// Returns false when one side has none (a gap at the start or end of the
// recording, or between two long gaps).
template <typename MissingFn>
bool Support(const MarkerGap& gap, size_t n, size_t window, MissingFn missing,
             size_t* frames, size_t* count) {
  *count = 0;
  size_t before[2], after[2];
  size_t nb = 0, na = 0;
  const size_t first = gap.start_frame > window ? gap.start_frame - window : 0;
  for (size_t i = gap.start_frame; i > first && nb < 2; --i) {
    if (!missing(i - 1)) before[nb++] = i - 1;
  }
  const size_t end = gap.start_frame + gap.length_frames;
  for (size_t i = end; i < n && i < end + window && na < 2; ++i) {
    if (!missing(i)) after[na++] = i;
  }
  if (nb == 0 || na == 0) return false;
  for (size_t k = nb; k > 0; --k) frames[(*count)++] = before[k - 1];
  for (size_t k = 0; k < na; ++k) frames[(*count)++] = after[k];
  return true;
}

void CheckTime(const std::vector<double>& time_s, size_t n, const std::string& name) {
  if (time_s.size() != n) {
    throw std::invalid_argument("gap fill: '" + name + "' has " + std::to_string(n) +
                                " samples but time has " + std::to_string(time_s.size()));
  }
}

}  // namespace

std::vector<MarkerGap> FindGaps(const MarkerTrajectory& marker,
                                const std::vector<double>& time_s) {
  CheckTime(time_s, marker.position_m.size(), marker.name);
  return Runs(marker.position_m.size(), time_s, marker.name,
              [&](size_t i) { return Missing(marker.position_m[i]); });
}

GapReport FillMarkerGaps(MarkerSet* markers, const GapFillOptions& options) {
  GapReport report;
  const std::vector<double>& t = markers->time_s;
  for (MarkerTrajectory& m : markers->markers) {
    const size_t n = m.position_m.size();
    const auto gaps = FindGaps(m, t);
    // Support frames are chosen on the recorded data, so a filled gap never
    // feeds the interpolation of the next one.
    const std::vector<Vec3> original = m.position_m;
    const size_t window = std::max<size_t>(2, options.max_gap_frames);
    const auto missing = [&](size_t i) { return Missing(original[i]); };
    for (const MarkerGap& g : gaps) {
      size_t frames[4], count = 0;
      if (g.length_frames > options.max_gap_frames ||
          !Support(g, n, window, missing, frames, &count)) {
        report.left.push_back(g);
        continue;
      }
      double ts[4], xs[4], ys[4], zs[4];
      for (size_t k = 0; k < count; ++k) {
        ts[k] = t[frames[k]];
        xs[k] = original[frames[k]].x;
        ys[k] = original[frames[k]].y;
        zs[k] = original[frames[k]].z;
      }
      for (size_t i = g.start_frame; i < g.start_frame + g.length_frames; ++i) {
        m.position_m[i] = Vec3{Lagrange(ts, xs, count, t[i]), Lagrange(ts, ys, count, t[i]),
                               Lagrange(ts, zs, count, t[i])};
      }
      report.filled.push_back(g);
    }
  }
  return report;
}

GapReport FillGaps(const std::vector<double>& time_s, std::vector<double>* values,
                   const std::string& name, const GapFillOptions& options) {
  GapReport report;
  const size_t n = values->size();
  CheckTime(time_s, n, name);
  const std::vector<double> original = *values;
  const size_t window = std::max<size_t>(2, options.max_gap_frames);
  const auto missing = [&](size_t i) { return std::isnan(original[i]); };
  for (const MarkerGap& g : Runs(n, time_s, name, missing)) {
    size_t frames[4], count = 0;
    if (g.length_frames > options.max_gap_frames ||
        !Support(g, n, window, missing, frames, &count)) {
      report.left.push_back(g);
      continue;
    }
    double ts[4], vs[4];
    for (size_t k = 0; k < count; ++k) {
      ts[k] = time_s[frames[k]];
      vs[k] = original[frames[k]];
    }
    for (size_t i = g.start_frame; i < g.start_frame + g.length_frames; ++i) {
      (*values)[i] = Lagrange(ts, vs, count, time_s[i]);
    }
    report.filled.push_back(g);
  }
  return report;
}

}  // namespace ankletune::datasets
