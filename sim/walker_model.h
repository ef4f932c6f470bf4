// The walker and the two belts as an MJCF model, generated from the subject.
//
// A reduced human for MuJoCo 2.2: one rigid pelvis/trunk (HAT) body on a
// free joint and two legs, each with a 2-DOF hip (abduction, then
// flexion, from the pelvis), a knee and a sagittal ankle; each
// foot touches the ground through three spheres (heel, medial and lateral
// toe). Segment masses and lengths scale with the subject's mass and leg
// length by Winter's anthropometric table (Winter, "Biomechanics and Motor
// Control of Human Movement", 4th ed., table 4.1). The left shank carries
// the prosthesis; its ankle joint has no muscle, only the moment the
// simulated series-elastic actuator applies.
//
// Terrain: each belt is a box on a vertical slide joint with spring
// stiffness k_ground and light damping (a rigid belt is welded to the world),
// so a foot sinks W/k as on the Variable Stiffness Treadmill 2. Contacts use
// solref "0.004 1" with a 1 ms step, which keeps contact penetration near
// 0.03 mm so the compliance is the belt spring's, not the contact model's.
// Axes follow DESIGN.md: x = mediolateral (right positive), y = forward
// (AP), z = up.
#pragma once

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

namespace ankletune::sim {

// Segment dimensions derived from the subject (all SI).
struct WalkerGeometry {
  double total_mass_kg = 59.0;
  double hat_mass_kg = 0.0;        // head, arms, trunk and pelvis
  double thigh_mass_kg = 0.0;
  double shank_mass_kg = 0.0;
  double foot_mass_kg = 0.0;
  double thigh_length_m = 0.0;
  double shank_length_m = 0.0;
  double ankle_height_m = 0.0;     // ankle axis above the sole
  double heel_back_m = 0.0;        // heel behind the ankle axis
  double toe_front_m = 0.0;        // toe tip in front of the ankle axis
  // Forefoot contact (sphere centres) in front of the ankle axis: under the
  // forefoot, not at the tip, since the foot rolls over its forefoot and the
  // toes carry little load; this sets the moment at which the heel rises
  // (about body weight times this lever in single support).
  double forefoot_contact_m = 0.0;
  double hip_half_width_m = 0.0;   // hip joint centre from the midline
  double trunk_length_m = 0.0;
  double contact_radius_m = 0.02;
  // Foot progression angle (rad, toes out): the foot's contact spheres, box
  // and markers turn about the ankle's vertical axis; 0 = feet straight.
  double toe_out_rad = 0.0;
};

// Winter's proportions for a subject of `mass_kg` with hip-to-floor
// `leg_length_m`.
WalkerGeometry MakeWalkerGeometry(double mass_kg, double leg_length_m);

struct TerrainSpec {
  // +inf = rigid belt (welded to the world).
  double k_left_n_per_m = 0.0;
  double k_right_n_per_m = 0.0;
  double belt_mass_kg = 10.0;
  double belt_damping_n_s_per_m = 500.0;
};

// The MJCF text of the walker on its two belts.
std::string BuildWalkerMjcf(const WalkerGeometry& geometry, const TerrainSpec& terrain);

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Compiles MJCF text through an in-memory VFS. Throws std::runtime_error with
// MuJoCo's message if the model does not compile.
ModelPtr CompileMjcf(const std::string& mjcf);

}  // namespace ankletune::sim
