// MJCF generation for the walker on two belts (see walker_model.h).
#include "sim/walker_model.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace ankletune::sim {
namespace {

// The MJCF compiler keeps global state in MuJoCo 2.2; rollouts in parallel
// threads compile one at a time, then step independently.
std::mutex& CompileMutex() {
  static std::mutex mutex;
  return mutex;
}

// The prosthesis' ankle: bearing and ball-screw drive friction reflected to
// the joint. Without it the unloaded foot (about 0.03 kg m^2 with the
// rotor's reflected inertia) rings at 15-30 Hz on the series spring under
// the AC's motor loop (at 30 Hz) and slaps the belt at the next strike.
constexpr double kProsthesisAnkleDampingNmsPerRad = 3.0;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// One leg; `side` is -1 for left (x < 0), +1 for right.
void AppendLeg(std::ostringstream& os, const WalkerGeometry& g, const char* p, int side) {
  const double hx = side * g.hip_half_width_m;
  const double r = g.contact_radius_m;
  const double sole_z = -g.ankle_height_m + r;  // sphere centres above the sole
  const double thigh_r = 0.06, shank_r = 0.045;
  // Abduction moves the foot away from the midline: +y axis on the left,
  // -y on the right, so both legs share the sign convention.
  const char* add_axis = side < 0 ? "0 1 0" : "0 -1 0";
  // Toe-out (foot progression angle): the foot's contact geometry turns
  // about the ankle's vertical axis, toes away from the midline; the ankle
  // axis stays the sagittal one the device and the walker control.
  const double yaw = -side * g.toe_out_rad;
  auto FootXy = [yaw](double x, double y) {
    if (yaw == 0.0) return Num(x) + " " + Num(y);
    return Num(x * std::cos(yaw) - y * std::sin(yaw)) + " " + Num(x * std::sin(yaw) + y * std::cos(yaw));
  };
  os << "<body name='" << p << "thigh' pos='" << Num(hx) << " 0 0'>\n"
     << " <joint name='" << p << "hip_add' axis='" << add_axis << "' range='-0.6 0.8'/>\n"
     << " <joint name='" << p << "hip_flex' axis='1 0 0' range='-0.8 1.6'/>\n"
     << " <geom name='" << p << "thigh' type='capsule' size='" << Num(thigh_r)
     << "' fromto='0 0 -0.02 0 0 " << Num(-g.thigh_length_m + thigh_r) << "' mass='"
     << Num(g.thigh_mass_kg) << "' contype='2'/>\n"
     << " <body name='" << p << "shank' pos='0 0 " << Num(-g.thigh_length_m) << "'>\n"
     << "  <joint name='" << p << "knee' axis='-1 0 0' range='-0.05 2.3'/>\n"
     << "  <geom name='" << p << "shank' type='capsule' size='" << Num(shank_r)
     << "' fromto='0 0 -0.03 0 0 " << Num(-g.shank_length_m + 0.08) << "' mass='"
     << Num(g.shank_mass_kg) << "' contype='2'/>\n"
     << "  <site name='" << p << "tibia_imu' pos='0 0.05 " << Num(-0.6 * g.shank_length_m)
     << "' size='0.01'/>\n"
     << "  <body name='" << p << "foot' pos='0 0 " << Num(-g.shank_length_m) << "'>\n"
     << "   <joint name='" << p << "ankle' axis='1 0 0' range='" << (side < 0 ? "-0.34 0.25" : "-0.6 0.5")
     << "' solreflimit='0.002 1'"
     << (side < 0 ? " damping='" + Num(kProsthesisAnkleDampingNmsPerRad) + "'" : std::string())
     << "/>\n"
     << "   <geom name='" << p << "foot' type='box' size='0.04 "
     << Num(0.5 * (g.heel_back_m + g.toe_front_m)) << " 0.02' pos='"
     << FootXy(0.0, 0.5 * (g.toe_front_m - g.heel_back_m)) << " " << Num(-g.ankle_height_m + 0.03)
     << "'" << (yaw != 0.0 ? " euler='0 0 " + Num(yaw) + "'" : std::string()) << " mass='"
     << Num(g.foot_mass_kg) << "'/>\n"
     << "   <geom name='" << p << "heel' type='sphere' size='" << Num(r) << "' pos='"
     << FootXy(0.0, -g.heel_back_m + r) << " " << Num(sole_z) << "' mass='0.001' contype='1'/>\n"
     << "   <geom name='" << p << "toe_in' type='sphere' size='" << Num(r) << "' pos='"
     << FootXy(-side * 0.03, g.forefoot_contact_m) << " " << Num(sole_z)
     << "' mass='0.001' contype='1'/>\n"
     << "   <geom name='" << p << "toe_out' type='sphere' size='" << Num(r) << "' pos='"
     << FootXy(side * 0.03, g.forefoot_contact_m) << " " << Num(sole_z)
     << "' mass='0.001' contype='1'/>\n"
     << "   <site name='" << (side < 0 ? "LHEE" : "RHEE") << "' pos='"
     << FootXy(0.0, -g.heel_back_m) << " " << Num(-g.ankle_height_m + 0.04) << "' size='0.008'/>\n"
     << "   <site name='" << (side < 0 ? "LTOE" : "RTOE") << "' pos='"
     << FootXy(0.0, g.toe_front_m - 0.04) << " " << Num(-g.ankle_height_m + 0.03) << "' size='0.008'/>\n"
     << "  </body>\n </body>\n</body>\n";
}

void AppendBelt(std::ostringstream& os, const char* name, double x_centre_m, double k_n_per_m,
                const TerrainSpec& t) {
  os << "<body name='" << name << "' pos='" << Num(x_centre_m) << " 0 0'>\n";
  if (std::isfinite(k_n_per_m)) {
    os << " <joint name='" << name << "_z' type='slide' axis='0 0 1' limited='false' stiffness='"
       << Num(k_n_per_m) << "' damping='" << Num(t.belt_damping_n_s_per_m)
       << "' armature='0'/>\n";
  }
  // Long enough for the longest overground trial (500 strides at 1.5 m/s).
  os << " <geom name='" << name << "' type='box' size='0.25 400 0.05' pos='0 395 -0.05' mass='"
     << Num(t.belt_mass_kg) << "' contype='0' conaffinity='3'/>\n</body>\n";
}

}  // namespace

WalkerGeometry MakeWalkerGeometry(double mass_kg, double leg_length_m) {
  WalkerGeometry g;
  // Winter: leg length (greater trochanter to floor) = 0.530 H.
  const double height_m = leg_length_m / 0.530;
  g.total_mass_kg = mass_kg;
  g.thigh_mass_kg = 0.100 * mass_kg;
  g.shank_mass_kg = 0.0465 * mass_kg;
  g.foot_mass_kg = 0.0145 * mass_kg;
  g.hat_mass_kg = mass_kg - 2.0 * (g.thigh_mass_kg + g.shank_mass_kg + g.foot_mass_kg);
  g.thigh_length_m = 0.245 * height_m;
  g.shank_length_m = 0.246 * height_m;
  g.ankle_height_m = leg_length_m - g.thigh_length_m - g.shank_length_m;
  const double foot_length_m = 0.152 * height_m;
  g.heel_back_m = 0.22 * foot_length_m;
  g.toe_front_m = 0.78 * foot_length_m;
  g.forefoot_contact_m = 0.62 * foot_length_m;  // 0.16 m at 0.9 m leg length
  g.hip_half_width_m = 0.05 * height_m;  // hip joint centres ≈ 0.17 m apart
  g.trunk_length_m = 0.288 * height_m;
  return g;
}

std::string BuildWalkerMjcf(const WalkerGeometry& g, const TerrainSpec& t) {
  std::ostringstream os;
  const double leg_m = g.thigh_length_m + g.shank_length_m + g.ankle_height_m;
  // Solver tolerance 1e-6 instead of MuJoCo's 1e-8: 14 % less CPU, and the
  // acceptance matrix passes with either (sim/README.md, "Contacts").
  os << "<mujoco model='ankletune_walker'>\n"
     << "<compiler angle='radian' inertiafromgeom='true'/>\n"
     << "<option timestep='0.001' integrator='Euler' gravity='0 0 -9.81' noslip_iterations='3' tolerance='1e-6'/>\n"
     << "<size nconmax='64' njmax='256'/>\n"
     << "<default>\n"
     << " <joint limited='true' armature='0.02' damping='1'/>\n"
     << " <geom contype='0' conaffinity='0' condim='4' friction='1 0.03 0.0001'"
        " solref='0.004 1'/>\n"
     << " <motor ctrllimited='false'/>\n"
     << "</default>\n<worldbody>\n";
  AppendBelt(os, "belt_left", -0.26, t.k_left_n_per_m, t);
  AppendBelt(os, "belt_right", 0.26, t.k_right_n_per_m, t);
  // The walker starts with its feet just touching the belts.
  os << "<body name='pelvis' pos='0 0 " << Num(leg_m + 0.001) << "'>\n"
     << "<freejoint name='root'/>\n"
     << "<geom name='trunk' type='capsule' size='0.13' fromto='0 0 0.12 0 0 "
     << Num(g.trunk_length_m + 0.1) << "' mass='" << Num(0.85 * g.hat_mass_kg)
     << "' contype='2'/>\n"
     << "<geom name='pelvis' type='box' size='" << Num(g.hip_half_width_m + 0.04)
     << " 0.08 0.07' pos='0 0 0.03' mass='" << Num(0.15 * g.hat_mass_kg) << "' contype='2'/>\n"
     << "<site name='LASI' pos='" << Num(-g.hip_half_width_m - 0.03) << " 0.09 0.07' size='0.008'/>\n"
     << "<site name='RASI' pos='" << Num(g.hip_half_width_m + 0.03) << " 0.09 0.07' size='0.008'/>\n"
     << "<site name='LPSI' pos='-0.045 -0.1 0.09' size='0.008'/>\n"
     << "<site name='RPSI' pos='0.045 -0.1 0.09' size='0.008'/>\n";
  AppendLeg(os, g, "l_", -1);
  AppendLeg(os, g, "r_", +1);
  os << "</body>\n</worldbody>\n<actuator>\n";
  for (const char* p : {"l_", "r_"}) {
    for (const char* j : {"hip_add", "hip_flex", "knee", "ankle"}) {
      os << " <motor name='" << p << j << "' joint='" << p << j << "' gear='1'/>\n";
    }
  }
  os << "</actuator>\n</mujoco>\n";
  return os.str();
}

ModelPtr CompileMjcf(const std::string& mjcf) {
  std::lock_guard<std::mutex> lock(CompileMutex());
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kName = "walker.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(mjcf.size())) != 0) {
    throw std::runtime_error("MuJoCo VFS: cannot allocate the walker model file");
  }
  const int index = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[index], mjcf.data(), mjcf.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML(kName, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model == nullptr) {
    throw std::runtime_error(std::string("MuJoCo cannot compile the walker model: ") + error);
  }
  return ModelPtr(model);
}

}  // namespace ankletune::sim
