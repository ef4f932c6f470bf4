// Config files: what is read, and the clear errors for bad input.
#include "sim/simulation_config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "datasets/input_error.h"

namespace ankletune::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kTolerance = 1e-9;
constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

fs::path Write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(ANKLETUNE_BINARY_DIR) / "sim_config_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

std::string ErrorOf(const fs::path& p) {
  try {
    LoadSimulationConfig(p);
  } catch (const datasets::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SimulationConfig, ReadsEveryFieldInFileUnits) {
  const fs::path p = Write("ok.toml", R"(
[subject]
mass_kg = 61.5
leg_length_m = 0.88
[terrain]
left_kn_per_m = 63
right_kn_per_m = "rigid"
[walking]
speed_m_per_s = 0.7
[controller]
kind = "admittance"
k_d_nm_per_deg = 20
feedback_gain_k = 0.3
b_d_nms_per_deg = 0.5
[trial]
strides = 12
seed = 42
warmup_strides = 2
)");
  const SimulationConfig c = LoadSimulationConfig(p);
  EXPECT_NEAR(c.subject.mass_kg, 61.5, kTolerance);
  EXPECT_NEAR(c.subject.leg_length_m, 0.88, kTolerance);
  EXPECT_NEAR(c.k_left_n_per_m, 63000.0, kTolerance);
  EXPECT_TRUE(std::isinf(c.k_right_n_per_m));
  EXPECT_NEAR(c.speed_m_per_s, 0.7, kTolerance);
  EXPECT_NEAR(c.walking.speed_m_per_s, 0.7, kTolerance);
  EXPECT_EQ(c.controller, datasets::ControllerKind::kAdmittance);
  EXPECT_NEAR(c.k_d_nm_per_rad, 20.0 / kRadPerDeg, 1e-6);
  EXPECT_NEAR(c.feedback_gain_k, 0.3, kTolerance);
  EXPECT_NEAR(c.b_d_nms_per_rad, 0.5 / kRadPerDeg, 1e-6);
  EXPECT_EQ(c.strides, 12);
  EXPECT_EQ(c.seed, 42u);
  EXPECT_EQ(c.warmup_strides, 2);
  const controllers::ParameterBlock block = c.MakeParameterBlock();
  EXPECT_EQ(controllers::ValidateParameterBlock(block), controllers::ParameterFault::kNone);
  EXPECT_NEAR(static_cast<double>(block.admittance.k_d_nm_per_rad), 20.0 / kRadPerDeg, 1e-3);
}

TEST(SimulationConfig, ReadsTheGaitReferenceAndRefusesAnUnknownOne) {
  EXPECT_EQ(LoadSimulationConfig(Write("walker.toml", "[controller]\nkind = \"tibia\"\n")).calibration.reference,
            GaitReference::kWalkerStance);
  EXPECT_EQ(LoadSimulationConfig(Write("healthy.toml", "[controller]\ngait_reference = \"healthy\"\n"))
                .calibration.reference,
            GaitReference::kHealthyPhaseMapped);
  const std::string e = ErrorOf(Write("reference.toml", "[controller]\ngait_reference = \"human\"\n"));
  EXPECT_NE(e.find("reference.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("controller.gait_reference = \"human\""), std::string::npos) << e;
  EXPECT_NE(e.find("\"walker\" or \"healthy\""), std::string::npos) << e;
}

TEST(SimulationConfig, ReadsThePreSwingKneeAndRefusesOneOutOfRange) {
  const SimulationConfig absent = LoadSimulationConfig(Write("plain.toml", "[walking]\nspeed_m_per_s = 0.65\n"));
  EXPECT_EQ(absent.walking.pre_swing_knee_rad, WalkingOptions{}.pre_swing_knee_rad);
  EXPECT_EQ(absent.walking.pre_swing_knee_kp, WalkingOptions{}.pre_swing_knee_kp);
  const SimulationConfig person = LoadSimulationConfig(
      Write("pre_swing.toml", "[walking]\npre_swing_knee_deg = 40.0\npre_swing_knee_nm_per_rad = 200.0\n"));
  EXPECT_NEAR(person.walking.pre_swing_knee_rad, 40.0 * 3.14159265358979323846 / 180.0, 1e-12);
  EXPECT_EQ(person.walking.pre_swing_knee_kp, 200.0);
  const std::string e = ErrorOf(Write("knee.toml", "[walking]\n\npre_swing_knee_deg = 80.0\n"));
  EXPECT_NE(e.find("knee.toml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("walking.pre_swing_knee_deg = 80"), std::string::npos) << e;
  EXPECT_NE(e.find("0 to 68.75"), std::string::npos) << e;
  const std::string g = ErrorOf(Write("gain.toml", "[walking]\npre_swing_knee_nm_per_rad = 0.0\n"));
  EXPECT_NE(g.find("gain.toml:2:"), std::string::npos) << g;
  EXPECT_NE(g.find("walking.pre_swing_knee_nm_per_rad = 0"), std::string::npos) << g;
}

TEST(SimulationConfig, ReadsTheTerminalSwingKneeAndRefusesOneOutOfRange) {
  const SimulationConfig absent = LoadSimulationConfig(Write("plain.toml", "[walking]\nspeed_m_per_s = 0.65\n"));
  EXPECT_LT(absent.walking.terminal_swing_knee_rad, 0.0);  // off
  const SimulationConfig person =
      LoadSimulationConfig(Write("terminal.toml", "[walking]\nterminal_swing_knee_deg = 25.0\n"));
  EXPECT_NEAR(person.walking.terminal_swing_knee_rad, 25.0 * 3.14159265358979323846 / 180.0, 1e-12);
  const std::string e = ErrorOf(Write("swing.toml", "[walking]\n\nterminal_swing_knee_deg = -3\n"));
  EXPECT_NE(e.find("swing.toml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("walking.terminal_swing_knee_deg = -3"), std::string::npos) << e;
  EXPECT_NE(e.find("0 to 68.75"), std::string::npos) << e;
}

TEST(SimulationConfig, ReadsTheLanesAndToeOutAndRefusesOnesOutOfRange) {
  const SimulationConfig absent = LoadSimulationConfig(Write("plain.toml", "[walking]\nspeed_m_per_s = 0.65\n"));
  EXPECT_EQ(absent.walking.toe_out_rad, 0.0);
  EXPECT_EQ(absent.walking.lane_min_ankle_m, 0.0);
  const SimulationConfig lanes = LoadSimulationConfig(Write("lanes.toml", "[walking]\nlanes = \"own-belt\"\n"));
  EXPECT_NEAR(lanes.walking.toe_out_rad, 6.0 * 3.14159265358979323846 / 180.0, 1e-12);
  EXPECT_EQ(lanes.walking.lane_min_ankle_m, 0.04);
  EXPECT_EQ(lanes.walking.step_half_width_m, 0.065);
  const SimulationConfig toe = LoadSimulationConfig(
      Write("toe.toml", "[walking]\nlanes = \"own-belt\"\ntoe_out_deg = 7.5\n"));
  EXPECT_NEAR(toe.walking.toe_out_rad, 7.5 * 3.14159265358979323846 / 180.0, 1e-12);
  EXPECT_EQ(toe.walking.lane_min_ankle_m, 0.04);
  const std::string e = ErrorOf(Write("toe_out.toml", "[walking]\n\ntoe_out_deg = 25\n"));
  EXPECT_NE(e.find("toe_out.toml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("walking.toe_out_deg = 25"), std::string::npos) << e;
  EXPECT_NE(e.find("0 to 20"), std::string::npos) << e;
  const std::string n = ErrorOf(Write("toe_in.toml", "[walking]\ntoe_out_deg = -1\n"));
  EXPECT_NE(n.find("0 to 20"), std::string::npos) << n;
  const std::string l = ErrorOf(Write("lane.toml", "[walking]\nlanes = \"split\"\n"));
  EXPECT_NE(l.find("lane.toml:2:"), std::string::npos) << l;
  EXPECT_NE(l.find("\"free\" or \"own-belt\""), std::string::npos) << l;
}

TEST(SimulationConfig, UnknownKeyNamesTheKeyAndLine) {
  const std::string e = ErrorOf(Write("unknown.toml", "[terrain]\nleft_kn_per_m = 63\nlfet = 2\n"));
  EXPECT_NE(e.find("unknown key 'terrain.lfet'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown.toml:3:"), std::string::npos) << e;
  const std::string s = ErrorOf(Write("section.toml", "[terain]\nleft_kn_per_m = 63\n"));
  EXPECT_NE(s.find("unknown section 'terain'"), std::string::npos) << s;
}

TEST(SimulationConfig, NegativeStiffnessIsRefused) {
  const std::string e = ErrorOf(Write("neg.toml", "[terrain]\nright_kn_per_m = -25\n"));
  EXPECT_NE(e.find("terrain.right_kn_per_m"), std::string::npos) << e;
  EXPECT_NE(e.find("positive"), std::string::npos) << e;
  const std::string w = ErrorOf(Write("word.toml", "[terrain]\nright_kn_per_m = \"soft\"\n"));
  EXPECT_NE(w.find("\"rigid\""), std::string::npos) << w;
}

TEST(SimulationConfig, KdOutsideTheDeviceRangeIsRefused) {
  const std::string e =
      ErrorOf(Write("kd.toml", "[controller]\nkind = \"admittance\"\nk_d_nm_per_deg = 80\n"));
  EXPECT_NE(e.find("controller.k_d_nm_per_deg = 80"), std::string::npos) << e;
  EXPECT_NE(e.find("device range 4 to 40"), std::string::npos) << e;
}

TEST(SimulationConfig, MissingOrBrokenParameterImageIsRefused) {
  const std::string e =
      ErrorOf(Write("lut.toml", "[controller]\nparameter_image = \"no_such_luts.bin\"\n"));
  EXPECT_NE(e.find("no_such_luts.bin: parameter image (LUTs) not found"), std::string::npos) << e;
  const fs::path bad = Write("short.bin", "not a parameter block");
  const std::string s = ErrorOf(Write("lut2.toml", "[controller]\nparameter_image = \"short.bin\"\n"));
  EXPECT_NE(s.find("bytes, expected"), std::string::npos) << s;
}

TEST(SimulationConfig, ReadsAValidParameterImage) {
  controllers::ParameterBlock block = controllers::MakeDefaultParameterBlock();
  block.parameter_set_id = 9;
  controllers::SealParameterBlock(&block);
  const fs::path dir = fs::path(ANKLETUNE_BINARY_DIR) / "sim_config_test";
  fs::create_directories(dir);
  std::ofstream(dir / "good.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(&block), sizeof block);
  const SimulationConfig c =
      LoadSimulationConfig(Write("lut3.toml", "[controller]\nparameter_image = \"good.bin\"\n"));
  ASSERT_TRUE(c.parameter_image.has_value());
  EXPECT_EQ(c.MakeParameterBlock().parameter_set_id, 9u);
}

TEST(SimulationConfig, SyntaxErrorNamesLineAndColumn) {
  const std::string e = ErrorOf(Write("syntax.toml", "[trial]\nstrides = = 3\n"));
  EXPECT_NE(e.find("syntax.toml:2:"), std::string::npos) << e;
}

TEST(SimulationConfig, WrongTypeIsRefused) {
  const std::string e = ErrorOf(Write("type.toml", "[trial]\nstrides = \"many\"\n"));
  EXPECT_NE(e.find("trial.strides: expected an integer"), std::string::npos) << e;
}

}  // namespace
}  // namespace ankletune::sim
