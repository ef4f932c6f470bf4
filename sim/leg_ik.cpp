// Leg inverse kinematics (see leg_ik.h).
#include "sim/leg_ik.h"

#include <algorithm>
#include <cmath>

namespace ankletune::sim {

LegAngles SolveLegIk(const double p[3], double l1, double l2, int side) {
  LegAngles out;
  const double px = p[0], py = p[1], pz = p[2];
  out.hip_add_rad = std::atan2(side * px, -pz);
  const double down_m = std::sqrt(px * px + pz * pz);  // in the flexion plane
  double reach_m = std::sqrt(py * py + down_m * down_m);
  reach_m = std::clamp(reach_m, std::abs(l1 - l2) + 1e-6, 0.999 * (l1 + l2));
  const double cos_k = std::clamp((reach_m * reach_m - l1 * l1 - l2 * l2) / (2.0 * l1 * l2),
                                  -1.0, 1.0);
  out.knee_rad = std::acos(cos_k);
  out.hip_flex_rad = std::atan2(py, down_m) +
                     std::atan2(l2 * std::sin(out.knee_rad), l1 + l2 * std::cos(out.knee_rad));
  return out;
}

}  // namespace ankletune::sim
