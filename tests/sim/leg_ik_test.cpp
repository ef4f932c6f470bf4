// Leg IK against MuJoCo's own forward kinematics of the generated walker.
#include "sim/leg_ik.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sim/walker_model.h"

namespace ankletune::sim {
namespace {

constexpr double kAngleToleranceRad = 1e-6;

TEST(LegIk, InvertsMuJoCoForwardKinematicsOnBothLegs) {
  const WalkerGeometry g = MakeWalkerGeometry(59.0, 0.9);
  TerrainSpec terrain;
  terrain.k_left_n_per_m = terrain.k_right_n_per_m = INFINITY;
  ModelPtr model = CompileMjcf(BuildWalkerMjcf(g, terrain));
  DataPtr data(mj_makeData(model.get()));
  const double poses[][3] = {{0.2, 0.4, 0.6}, {-0.1, -0.3, 0.1}, {0.05, 1.0, 1.4}, {0.3, 0.0, 0.15}};  // straighter than 0.999 reach is clamped
  for (int side : {-1, 1}) {
    const std::string p = side < 0 ? "l_" : "r_";
    auto qadr = [&](const char* j) {
      return model->jnt_qposadr[mj_name2id(model.get(), mjOBJ_JOINT, (p + j).c_str())];
    };
    for (const auto& pose : poses) {
      mj_resetData(model.get(), data.get());
      data->qpos[qadr("hip_add")] = pose[0];
      data->qpos[qadr("hip_flex")] = pose[1];
      data->qpos[qadr("knee")] = pose[2];
      mj_forward(model.get(), data.get());
      const int foot = mj_name2id(model.get(), mjOBJ_BODY, (p + "foot").c_str());
      const int hip = mj_name2id(model.get(), mjOBJ_JOINT, (p + "hip_add").c_str());
      double rel[3];
      for (int k = 0; k < 3; ++k) rel[k] = data->xpos[3 * foot + k] - data->xanchor[3 * hip + k];
      const LegAngles a = SolveLegIk(rel, g.thigh_length_m, g.shank_length_m, side);
      EXPECT_NEAR(a.hip_add_rad, pose[0], kAngleToleranceRad) << p;
      EXPECT_NEAR(a.hip_flex_rad, pose[1], kAngleToleranceRad) << p;
      EXPECT_NEAR(a.knee_rad, pose[2], kAngleToleranceRad) << p;
    }
  }
}

TEST(LegIk, PullsUnreachableTargetsToAlmostStraight) {
  const double far[3] = {0.0, 0.0, -5.0};
  const LegAngles a = SolveLegIk(far, 0.4, 0.4, -1);
  // cos k = (0.999^2 * 0.64 - 0.32) / 0.32  ->  k = acos(...)
  const double reach = 0.999 * 0.8;
  const double expected_k = std::acos((reach * reach - 0.32) / 0.32);
  EXPECT_NEAR(a.knee_rad, expected_k, kAngleToleranceRad);
  EXPECT_NEAR(a.hip_add_rad, 0.0, kAngleToleranceRad);
  EXPECT_NEAR(a.hip_flex_rad, std::atan2(0.4 * std::sin(expected_k), 0.4 + 0.4 * std::cos(expected_k)),
              kAngleToleranceRad);
}

}  // namespace
}  // namespace ankletune::sim
