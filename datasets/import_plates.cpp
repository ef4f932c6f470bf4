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

// A CoP within this of a foot's heel-toe segment lies under that foot (half
// a foot's width; on the treadmill file a foot alone on a belt keeps its CoP
// within 12 mm of the segment, a CoP shared by both feet lies 40-200 mm off).
constexpr double kUnderFoot_m = 0.04;

// The foot (0 left, 1 right) whose heel-toe segment alone has the CoP
// under it at frame i; -1 when both or neither do.
int FrameOwner(const Vec3& p, const MarkerTrajectory* const heel[2],
               const MarkerTrajectory* const toe[2], size_t i) {
  bool under[2] = {false, false};
  for (int f = 0; f < 2; ++f) {
    if (!heel[f]) continue;
    const double d =
        DistanceToSegment(p.x, p.y, heel[f]->position_m[i], toe[f] ? toe[f]->position_m[i] : Vec3{});
    under[f] = d <= kUnderFoot_m;  // NaN (heel occluded): not under
  }
  if (under[0] == under[1]) return -1;
  return under[0] ? 0 : 1;
}

void Add(double f, const Vec3& p, size_t i, std::vector<double>* sum_f, std::vector<double>* sum_x,
         std::vector<double>* sum_y) {
  (*sum_f)[i] += f;
  (*sum_x)[i] += f * p.x;
  (*sum_y)[i] += f * p.y;
}

// "2.79-2.90 s, 3.01 s" for sorted frame times one step apart within a run.
std::string FrameRuns(const std::vector<double>& t, double step_s) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  for (size_t a = 0; a < t.size();) {
    size_t b = a;
    while (b + 1 < t.size() && t[b + 1] - t[b] < 1.5 * step_s) ++b;
    if (a > 0) o << ", ";
    o << t[a];
    if (b > a) o << "-" << t[b];
    a = b + 1;
  }
  o << " s";
  return o.str();
}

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
    std::ostringstream msg;
    msg.setf(std::ios::fixed);
    msg.precision(2);
    msg << "plate " << c.plate + 1 << " contact " << pc.start_s << "-" << pc.end_s << " s: ";
    if (c.foot == -1) {
      ++report->contacts_left_out;
      pc.foot = "none";
      pc.frames_dropped = pc.frames;
      msg << "no foot near the CoP, left out";
      report->notes.push_back(msg.str());
    } else if (c.foot == 2) {
      // Touched by both feet: each frame goes to the one foot whose heel-toe
      // segment the plate's CoP lies under; a frame whose CoP is under both
      // or neither (both feet loading the belt) cannot be split and is
      // dropped for both feet, whatever the other plates carry then.
      std::vector<double> dropped_s;
      for (size_t i = c.begin; i < c.end; ++i) {
        const int owner = FrameOwner(cop[c.plate][i], heel, toe, i);
        if (owner < 0) {
          unknown[i] = 1;
          dropped_s.push_back(time[i]);
          continue;
        }
        (owner == 0 ? pc.frames_left : pc.frames_right) += 1;
        Add(fz[c.plate][i], cop[c.plate][i], i, &sum_f[owner], &sum_x[owner], &sum_y[owner]);
      }
      pc.frames_dropped = dropped_s.size();
      pc.foot = pc.frames_dropped == pc.frames ? "both (left out)" : "split";
      if (pc.frames_dropped == pc.frames) ++report->contacts_left_out;
      msg << "touched by both feet, split by the markers: left " << pc.frames_left
          << " frames, right " << pc.frames_right << " frames";
      if (!dropped_s.empty()) {
        msg << ", " << pc.frames_dropped << " frames dropped for both feet ("
            << FrameRuns(dropped_s, time[1] - time[0])
            << ": the CoP lies under neither foot alone, both feet load the plate)";
      }
      report->notes.push_back(msg.str());
    } else {
      pc.foot = c.foot == 0 ? "left" : "right";
      (c.foot == 0 ? pc.frames_left : pc.frames_right) = pc.frames;
      for (size_t i = c.begin; i < c.end; ++i) {
        Add(fz[c.plate][i], cop[c.plate][i], i, &sum_f[c.foot], &sum_x[c.foot], &sum_y[c.foot]);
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
      // a plate contact of its own; elsewhere its load is unknown (NaN).
      for (const auto& c : contacts) {
        if (c.foot != f) continue;  // split contacts: only the frames assigned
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
