// The generated MJCF: masses, lengths and belts as the subject and terrain
// ask, checked on the compiled MuJoCo model.
#include "sim/walker_model.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace ankletune::sim {
namespace {

constexpr double kMassToleranceKg = 1e-3;    // contact spheres weigh 1 g each
constexpr double kLengthToleranceM = 1e-9;

double SubtreeMass(const mjModel* m, int body) {
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) {
    int p = b;
    while (p != 0 && p != body) p = m->body_parentid[p];
    if (p == body) mass += m->body_mass[b];
  }
  return mass;
}

TEST(WalkerModel, WalkerWeighsTheSubjectAndBeltsAreSprungWhenCompliant) {
  const WalkerGeometry g = MakeWalkerGeometry(72.0, 0.95);
  TerrainSpec terrain;
  terrain.k_left_n_per_m = 63000.0;
  terrain.k_right_n_per_m = INFINITY;
  ModelPtr model = CompileMjcf(BuildWalkerMjcf(g, terrain));
  const mjModel* m = model.get();
  const int pelvis = mj_name2id(m, mjOBJ_BODY, "pelvis");
  // Winter's segment fractions; the 6 contact spheres add 6 g.
  EXPECT_NEAR(SubtreeMass(m, pelvis), 72.0 + 0.006, kMassToleranceKg);
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "l_thigh")], 0.100 * 72.0, kMassToleranceKg);
  // Leg: thigh + shank + ankle height = the subject's leg length.
  EXPECT_NEAR(g.thigh_length_m + g.shank_length_m + g.ankle_height_m, 0.95, kLengthToleranceM);
  const int left_slide = mj_name2id(m, mjOBJ_JOINT, "belt_left_z");
  ASSERT_GE(left_slide, 0);
  EXPECT_DOUBLE_EQ(m->jnt_stiffness[left_slide], 63000.0);
  EXPECT_EQ(m->jnt_type[left_slide], mjJNT_SLIDE);
  EXPECT_LT(mj_name2id(m, mjOBJ_JOINT, "belt_right_z"), 0) << "a rigid belt has no joint";
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.001);
  for (const char* site : {"LASI", "RASI", "LPSI", "RPSI", "LHEE", "RHEE", "LTOE", "RTOE"})
    EXPECT_GE(mj_name2id(m, mjOBJ_SITE, site), 0) << site;
}

// A compliant belt is a mass on a spring: with the walker held aloft it
// settles at -m g / k (closed form). The loaded case (W/k under the walker)
// is checked on whole simulated trials in simulate_test.cpp.
TEST(WalkerModel, UnloadedBeltSettlesAtItsOwnWeightOverK) {
  const WalkerGeometry g = MakeWalkerGeometry(59.0, 0.9);
  TerrainSpec terrain;
  terrain.k_left_n_per_m = terrain.k_right_n_per_m = 25000.0;
  terrain.belt_mass_kg = 40.0;
  terrain.belt_damping_n_s_per_m = 2000.0;
  ModelPtr model = CompileMjcf(BuildWalkerMjcf(g, terrain));
  DataPtr data(mj_makeData(model.get()));
  // Lift the walker far above the belts so only the belts load their springs.
  const int root = mj_name2id(model.get(), mjOBJ_JOINT, "root");
  data->qpos[model->jnt_qposadr[root] + 2] = 50.0;
  const int slide = mj_name2id(model.get(), mjOBJ_JOINT, "belt_left_z");
  for (int i = 0; i < 3000; ++i) {
    mj_step(model.get(), data.get());
    data->qpos[model->jnt_qposadr[root] + 2] = 50.0;  // hold the walker aloft
    for (int k = 0; k < 6; ++k) data->qvel[model->jnt_dofadr[root] + k] = 0.0;
  }
  constexpr double kSinkToleranceM = 1e-5;
  EXPECT_NEAR(data->qpos[model->jnt_qposadr[slide]], -40.0 * 9.81 / 25000.0, kSinkToleranceM);
}

// Toe-out turns each foot's contact geometry about the ankle's vertical
// axis, toes away from the midline: in the foot frame a sphere at (x0, y0)
// moves to (x0 cos a - y0 sin a, x0 sin a + y0 cos a) with a = -side * angle
// (closed form), so the inner toe sphere moves f sin(angle) - 0.03 (1 -
// cos(angle)) outward; the ankle axis stays the sagittal one.
TEST(WalkerModel, ToeOutTurnsTheFeetsContactSpheresAwayFromTheMidline) {
  WalkerGeometry g = MakeWalkerGeometry(59.0, 0.9);
  const double angle = 6.0 * 3.14159265358979323846 / 180.0;
  g.toe_out_rad = angle;
  TerrainSpec terrain;
  terrain.k_left_n_per_m = terrain.k_right_n_per_m = INFINITY;
  ModelPtr model = CompileMjcf(BuildWalkerMjcf(g, terrain));
  const mjModel* m = model.get();
  const double f = g.forefoot_contact_m;
  for (const int side : {-1, 1}) {
    const std::string p = side < 0 ? "l_" : "r_";
    const double* in = m->geom_pos + 3 * mj_name2id(m, mjOBJ_GEOM, (p + "toe_in").c_str());
    const double* out = m->geom_pos + 3 * mj_name2id(m, mjOBJ_GEOM, (p + "toe_out").c_str());
    const double* heel = m->geom_pos + 3 * mj_name2id(m, mjOBJ_GEOM, (p + "heel").c_str());
    // Outward distance from the ankle (x times side), and forward.
    EXPECT_NEAR(side * in[0], -0.03 * std::cos(angle) + f * std::sin(angle), kLengthToleranceM) << p;
    EXPECT_NEAR(in[1], f * std::cos(angle) + 0.03 * std::sin(angle), kLengthToleranceM) << p;
    EXPECT_NEAR(side * out[0], 0.03 * std::cos(angle) + f * std::sin(angle), kLengthToleranceM) << p;
    const double heel_y = -g.heel_back_m + g.contact_radius_m;
    EXPECT_NEAR(side * heel[0], heel_y * std::sin(angle), kLengthToleranceM) << p;
    const int ankle = mj_name2id(m, mjOBJ_JOINT, (p + "ankle").c_str());
    EXPECT_DOUBLE_EQ(m->jnt_axis[3 * ankle], 1.0) << p;
  }
}

}  // namespace
}  // namespace ankletune::sim
