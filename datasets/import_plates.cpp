// Step 3-4 of datasets/import.h: force-plate contacts assigned to a foot
// and merged into each foot's CoP.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "datasets/import_detail.h"

namespace ankletune::datasets::import_detail {
namespace {

constexpr double kMaxCopToFoot_m = 0.15;         // CoP farther from both feet: unexplained
constexpr size_t kMinContactFrames = 3;          // shorter runs are noise
constexpr size_t kSwingMarginFrames = 5;         // overground: known-unloaded margin

struct Contact {
  size_t plate, begin, end;  // [begin, end)
  int foot = -1;             // 0 left, 1 right, -1 none, 2 both
};

}  // namespace

// Fills the session's CoP track from per-plate tracks already in session
// coordinates: cop (ML, AP, VT) and vertical force.
void BuildCop(const std::vector<std::vector<Vec3>>& cop, const std::vector<std::vector<double>>& fz,
              const std::vector<PlateFoot>& fixed, const MarkerSet& m,
              const std::map<std::string, std::string>& roles, bool treadmill,
              const std::vector<double>& time, Session* s, ImportReport* report) {
  const size_t n = time.size();
  const MarkerTrajectory* heel[2] = {RoleMarker(m, roles, "LHEE"), RoleMarker(m, roles, "RHEE")};
  const MarkerTrajectory* toe[2] = {RoleMarker(m, roles, "LTOE"), RoleMarker(m, roles, "RTOE")};
  std::vector<Contact> contacts;
  for (size_t p = 0; p < cop.size(); ++p) {
    size_t i = 0;
    while (i < n) {
      if (std::isnan(cop[p][i].x)) {
        ++i;
        continue;
      }
      size_t j = i;
      while (j < n && !std::isnan(cop[p][j].x)) ++j;
      if (j - i >= kMinContactFrames) contacts.push_back(Contact{p, i, j});
      i = j;
    }
  }
  FootCop* feet[2] = {&s->cop.left, &s->cop.right};
  for (FootCop* f : feet) {
    f->cop_ml_m.assign(n, kNaN);
    f->cop_ap_m.assign(n, kNaN);
    f->force_vt_n.assign(n, treadmill ? 0.0 : kNaN);
  }
  std::vector<double> sum_f[2] = {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  std::vector<double> sum_x[2] = {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  std::vector<double> sum_y[2] = {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  std::vector<char> unknown(n, 0);
  for (auto& c : contacts) {
    const PlateFoot pf = c.plate < fixed.size() ? fixed[c.plate] : PlateFoot::kAuto;
    size_t nearest[2] = {0, 0}, unexplained = 0;
    if (pf == PlateFoot::kLeft) c.foot = 0;
    else if (pf == PlateFoot::kRight) c.foot = 1;
    else if (pf == PlateFoot::kNone) c.foot = -1;
    else {
      for (size_t i = c.begin; i < c.end; ++i) {
        double d[2] = {kNaN, kNaN};
        for (int f = 0; f < 2; ++f) {
          if (heel[f]) {
            d[f] = DistanceToSegment(cop[c.plate][i].x, cop[c.plate][i].y, heel[f]->position_m[i],
                                     toe[f] ? toe[f]->position_m[i] : Vec3{});
          }
        }
        int best = -1;
        if (!std::isnan(d[0]) && (std::isnan(d[1]) || d[0] <= d[1])) best = 0;
        else if (!std::isnan(d[1])) best = 1;
        if (best < 0 || d[best] > kMaxCopToFoot_m) {
          ++unexplained;
          continue;
        }
        ++nearest[best];
      }
      // Both feet: each nearest for a share of the contact that a heel
      // strike's brief CoP transient next to the other foot cannot reach.
      const size_t need = std::max(kBothFeetMinFrames, (c.end - c.begin) / 10);
      if (nearest[0] >= need && nearest[1] >= need) c.foot = 2;
      else if (nearest[0] + nearest[1] == 0 || 2 * unexplained > c.end - c.begin) c.foot = -1;
      else c.foot = nearest[0] >= nearest[1] ? 0 : 1;
    }
    PlateContact pc;
    pc.plate = c.plate;
    pc.start_s = time[c.begin];
    pc.end_s = time[c.end - 1];
    pc.frames = c.end - c.begin;
    for (size_t i = c.begin; i < c.end; ++i) pc.peak_force_n = std::max(pc.peak_force_n, fz[c.plate][i]);
    pc.foot = c.foot == 0 ? "left" : c.foot == 1 ? "right" : c.foot == 2 ? "both (left out)" : "none";
    if (c.foot == 2 || c.foot == -1) {
      ++report->contacts_left_out;
      std::ostringstream msg;
      msg.setf(std::ios::fixed);
      msg.precision(2);
      msg << "plate " << c.plate + 1 << " contact " << pc.start_s << "-" << pc.end_s << " s: "
          << (c.foot == 2 ? "touched by both feet (left " + std::to_string(nearest[0]) +
                                " frames, right " + std::to_string(nearest[1]) + ")"
                          : std::string("no foot near the CoP"))
          << ", left out";
      report->notes.push_back(msg.str());
      if (c.foot == 2) {
        for (size_t i = c.begin; i < c.end; ++i) unknown[i] = 1;
      }
    } else {
      for (size_t i = c.begin; i < c.end; ++i) {
        const double f = fz[c.plate][i];
        sum_f[c.foot][i] += f;
        sum_x[c.foot][i] += f * cop[c.plate][i].x;
        sum_y[c.foot][i] += f * cop[c.plate][i].y;
      }
    }
    report->contacts.push_back(pc);
  }
  for (int f = 0; f < 2; ++f) {
    for (size_t i = 0; i < n; ++i) {
      if (sum_f[f][i] > 0.0) {
        feet[f]->force_vt_n[i] = sum_f[f][i];
        feet[f]->cop_ml_m[i] = sum_x[f][i] / sum_f[f][i];
        feet[f]->cop_ap_m[i] = sum_y[f][i] / sum_f[f][i];
      }
    }
    if (!treadmill) {
      // Overground, a foot off every plate is in swing just before and after
      // a plate contact; elsewhere its load is unknown (NaN).
      for (const auto& c : contacts) {
        if (c.foot != f) continue;
        for (size_t k = 1; k <= kSwingMarginFrames; ++k) {
          if (c.begin >= k && std::isnan(feet[f]->force_vt_n[c.begin - k])) feet[f]->force_vt_n[c.begin - k] = 0.0;
          if (c.end - 1 + k < n && std::isnan(feet[f]->force_vt_n[c.end - 1 + k])) feet[f]->force_vt_n[c.end - 1 + k] = 0.0;
        }
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (!unknown[i]) continue;
    for (FootCop* f : feet) {
      f->force_vt_n[i] = kNaN;
      f->cop_ml_m[i] = f->cop_ap_m[i] = kNaN;
    }
  }
}

}  // namespace ankletune::datasets::import_detail
