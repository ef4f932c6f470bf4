// Top-level controller: each fault path asserts its flag and the safe
// output; the double-buffered swap applies only at a safe instant;
// bitwise determinism; limits.
#include "controllers/prosthesis_controller.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/controllers/sea_plant.h"

namespace ankletune::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kPeriodS = 0.001f;
constexpr double kStridePeriodS = 1.47;
constexpr double kStanceS = 0.6 * kStridePeriodS;
constexpr double kPeakMomentNm = 70.8;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool AllFinite(const ControlOutput& o) {
  return std::isfinite(o.motor_position_command_m) && std::isfinite(o.ankle_moment_nm) &&
         std::isfinite(o.desired_angle_rad) && std::isfinite(o.gait_percent);
}

// Parameters with a flat gait LUT (reference angle 0): the host plant loads
// the ankle with a pure external moment, and with the default gait LUT's
// +10 deg stance reference the TC would let that load drive the ankle past
// its +20 deg plausibility limit (a real foot meets the ground instead).
ParameterBlock WalkingParameters(uint32_t id = 0, float k_d_nm_per_deg = 15.0f) {
  ParameterBlock p = MakeDefaultParameterBlock();
  for (float& v : p.gait_lut.values) v = 0.0f;
  p.parameter_set_id = id;
  p.admittance.k_d_nm_per_rad = k_d_nm_per_deg * kNmPerDegInNmPerRad;
  SealParameterBlock(&p);
  return p;
}

// Closed-loop walking on the host plant, one controller period per Tick().
struct Walker {
  host::SeaPlant plant{host::SeaPlantConfig{}};
  ProsthesisController ctl;
  int step = 0;
  ControlOutput last{};

  explicit Walker(const ParameterBlock& p, ControllerMode mode) {
    plant.Reset(0.0);
    EXPECT_EQ(ctl.Init(p, mode), ParameterFault::kNone);
  }
  double Time() const { return step * static_cast<double>(kPeriodS); }
  double StrideTime() const { return std::fmod(Time(), kStridePeriodS); }
  SensorSample Sample() const {
    const double w = 2.0 * kPi / kStridePeriodS;
    return SensorSample{static_cast<float>(plant.ankle_angle_rad()),
                        static_cast<float>(plant.motor_position_m()),
                        static_cast<float>(0.2976 * w * std::sin(w * Time()))};
  }
  ControlOutput Tick() { return Tick(Sample()); }
  ControlOutput Tick(const SensorSample& s) {
    last = ctl.Step(s, kPeriodS);
    plant.Advance(kPeriodS, last.motor_position_command_m,
                  host::StanceMomentProfile(StanceTime(), kStanceS, kPeakMomentNm));
    ++step;
    return last;
  }
  double StanceTime() const { return StrideTime(); }
  void Run(double seconds) {
    const int n = static_cast<int>(seconds / static_cast<double>(kPeriodS));
    for (int i = 0; i < n; ++i) Tick();
  }
};

TEST(ProsthesisController, StepBeforeInitReportsNotInitialised) {
  ProsthesisController ctl;
  const ControlOutput o = ctl.Step(SensorSample{0.0f, 0.003f, 0.0f}, kPeriodS);
  EXPECT_EQ(o.faults, FaultBit(Fault::kNotInitialised));
  EXPECT_EQ(o.motor_position_command_m, 0.003f);
  EXPECT_TRUE(AllFinite(o));
  EXPECT_EQ(ctl.Step(SensorSample{0.0f, 1e30f, 0.0f}, kPeriodS).motor_position_command_m, 0.0f);
  EXPECT_EQ(ctl.Step(SensorSample{0.0f, kNaN, 0.0f}, kPeriodS).motor_position_command_m, 0.0f);
}

TEST(ProsthesisController, NanGyroLatchesFaultHoldsAndFallsBackToTibia) {
  Walker w(WalkingParameters(), ControllerMode::kAdmittance);
  w.Run(3.0 + 0.2);  // mid-stance of the third stride
  ASSERT_EQ(w.last.faults, 0u);
  ASSERT_EQ(w.ctl.state().effective_mode, ControllerMode::kAdmittance);
  const float held = w.last.motor_position_command_m;
  SensorSample s = w.Sample();
  s.tibia_gyro_rad_per_s = kNaN;
  const ControlOutput o = w.Tick(s);
  EXPECT_EQ(o.faults & FaultBit(Fault::kGyroNotFinite), FaultBit(Fault::kGyroNotFinite));
  EXPECT_EQ(o.motor_position_command_m, held);  // hold the last good command
  EXPECT_TRUE(AllFinite(o));
  EXPECT_FALSE(w.ctl.IsSafeInstant());
  // Sensors good again: the fault stays latched and the AC falls back to TC.
  for (int i = 0; i < 50; ++i) {
    const ControlOutput g = w.Tick();
    EXPECT_TRUE(AllFinite(g));
    EXPECT_NE(g.faults & FaultBit(Fault::kGyroNotFinite), 0u);
  }
  EXPECT_EQ(w.ctl.state().effective_mode, ControllerMode::kTibia);
  w.ctl.ClearFaults();
  w.Tick();
  EXPECT_EQ(w.last.faults, 0u);
  EXPECT_EQ(w.ctl.state().effective_mode, ControllerMode::kAdmittance);
}

TEST(ProsthesisController, AngleOutOfRangeOrNotFiniteHolds) {
  Walker w(WalkingParameters(), ControllerMode::kAdmittance);
  w.Run(2.0);
  const float held = w.last.motor_position_command_m;
  SensorSample s = w.Sample();
  s.ankle_angle_rad = 0.6f;  // 34 deg, beyond the +20 deg plausibility limit
  ControlOutput o = w.ctl.Step(s, kPeriodS);
  EXPECT_NE(o.faults & FaultBit(Fault::kAngleOutOfRange), 0u);
  EXPECT_EQ(o.motor_position_command_m, held);
  EXPECT_TRUE(AllFinite(o));
  s.ankle_angle_rad = std::numeric_limits<float>::infinity();
  o = w.ctl.Step(s, kPeriodS);
  EXPECT_NE(o.faults & FaultBit(Fault::kAngleNotFinite), 0u);
  EXPECT_EQ(o.motor_position_command_m, held);
  s = w.Sample();
  s.motor_position_m = kNaN;
  o = w.ctl.Step(s, kPeriodS);
  EXPECT_NE(o.faults & FaultBit(Fault::kMotorPositionNotFinite), 0u);
  EXPECT_EQ(o.motor_position_command_m, held);
  o = w.ctl.Step(w.Sample(), kNaN);
  EXPECT_NE(o.faults & FaultBit(Fault::kPeriodInvalid), 0u);
  EXPECT_EQ(o.motor_position_command_m, held);
  EXPECT_TRUE(AllFinite(o));
}

ParameterBlock Candidate(uint32_t id, float k_d_nm_per_deg) {
  return WalkingParameters(id, k_d_nm_per_deg);
}

TEST(ProsthesisController, BadCrcIsRefusedAndTheOldSetStays) {
  ProsthesisController ctl;
  ctl.Init(Candidate(1, 15.0f), ControllerMode::kAdmittance);
  ParameterBlock bad = Candidate(2, 20.0f);
  bad.admittance.k_d_nm_per_rad += 1.0f;  // changed after sealing
  EXPECT_EQ(ctl.RequestParameterSwap(bad), ParameterFault::kBadCrc);
  EXPECT_FALSE(ctl.swap_pending());
  for (int i = 0; i < 1000; ++i) ctl.Step(SensorSample{0.0f, 0.0f, 0.0f}, kPeriodS);
  EXPECT_EQ(ctl.active_parameters().parameter_set_id, 1u);
  EXPECT_NE(ctl.state().last_output.faults & FaultBit(Fault::kParameterRejected), 0u);
  EXPECT_EQ(ctl.state().last_swap_result, ParameterFault::kBadCrc);
}

TEST(ProsthesisController, OutOfRangeKdIsRefusedAndTheOldSetStays) {
  ProsthesisController ctl;
  ctl.Init(Candidate(1, 15.0f), ControllerMode::kAdmittance);
  EXPECT_EQ(ctl.RequestParameterSwap(Candidate(3, 55.0f)), ParameterFault::kKdOutOfRange);
  EXPECT_EQ(ctl.RequestParameterSwap(Candidate(4, 1.0f)), ParameterFault::kKdOutOfRange);
  for (int i = 0; i < 1000; ++i) ctl.Step(SensorSample{0.0f, 0.0f, 0.0f}, kPeriodS);
  EXPECT_EQ(ctl.active_parameters().parameter_set_id, 1u);
  EXPECT_EQ(ctl.active_parameters().admittance.k_d_nm_per_rad, 15.0f * kNmPerDegInNmPerRad);
  // Init with a bad block keeps the defaults and reports it.
  ProsthesisController other;
  EXPECT_EQ(other.Init(Candidate(5, 99.0f), ControllerMode::kTibia), ParameterFault::kKdOutOfRange);
  EXPECT_EQ(other.active_parameters().admittance.k_d_nm_per_rad, 15.0f * kNmPerDegInNmPerRad);
}

TEST(ProsthesisController, SwapRequestedMidStanceWaitsForSwing) {
  Walker w(Candidate(1, 15.0f), ControllerMode::kAdmittance);
  w.Run(3 * kStridePeriodS + 0.3);  // 20 % into the fourth stride: loaded stance
  ASSERT_GT(w.last.ankle_moment_nm, 20.0f);
  ASSERT_FALSE(w.ctl.IsSafeInstant());
  EXPECT_EQ(w.ctl.RequestParameterSwap(Candidate(42, 20.0f)), ParameterFault::kNotSafeInstant);
  EXPECT_TRUE(w.ctl.swap_pending());
  bool was_safe = false;
  int applied_at = -1;
  float gait_at_apply = -1.0f;
  float moment_at_apply = 1e9f;
  float prev_command = w.last.motor_position_command_m;
  for (int i = 0; i < 3000 && applied_at < 0; ++i) {
    was_safe = w.ctl.IsSafeInstant();
    const float gait_before = w.last.gait_percent;
    const float moment_before = w.last.ankle_moment_nm;
    const ControlOutput o = w.Tick();
    // The command stays continuous (rate limit) through the swap.
    EXPECT_LE(std::fabs(o.motor_position_command_m - prev_command),
              w.ctl.active_parameters().limits.motor_speed_max_m_per_s * kPeriodS * 1.0001f);
    prev_command = o.motor_position_command_m;
    if (w.ctl.active_parameters().parameter_set_id == 42u) {
      applied_at = i;
      gait_at_apply = gait_before;
      moment_at_apply = moment_before;
    } else {
      EXPECT_EQ(w.ctl.active_parameters().parameter_set_id, 1u);
    }
  }
  ASSERT_GE(applied_at, 0);
  EXPECT_TRUE(was_safe);  // applied at the first step after a safe instant
  EXPECT_GE(gait_at_apply, w.ctl.active_parameters().tibia.swing_start_percent);
  EXPECT_FALSE(w.ctl.swap_pending());
  EXPECT_EQ(w.ctl.state().swaps_applied, 1u);
  // Only once the foot was unloaded: the stance load had ended.
  EXPECT_LT(std::fabs(moment_at_apply), w.ctl.active_parameters().limits.swap_moment_max_nm);
  EXPECT_GT(applied_at * static_cast<double>(kPeriodS), 0.3 * kStridePeriodS);
  EXPECT_EQ(w.ctl.active_parameters().admittance.k_d_nm_per_rad, 20.0f * kNmPerDegInNmPerRad);
}

TEST(ProsthesisController, SwapAtStandstillAppliesAtTheNextStep) {
  ProsthesisController ctl;
  ctl.Init(Candidate(1, 15.0f), ControllerMode::kTibia);
  for (int i = 0; i < 1000; ++i) ctl.Step(SensorSample{0.0f, 0.0f, 0.0f}, kPeriodS);
  ASSERT_TRUE(ctl.IsSafeInstant());
  EXPECT_EQ(ctl.RequestParameterSwap(Candidate(9, 12.0f)), ParameterFault::kNone);
  EXPECT_EQ(ctl.active_parameters().parameter_set_id, 1u);
  ctl.Step(SensorSample{0.0f, 0.0f, 0.0f}, kPeriodS);
  EXPECT_EQ(ctl.active_parameters().parameter_set_id, 9u);
}

// A block as the bytes a CAN slot in flash holds, at an odd address (flash
// bytes carry no alignment promise).
std::vector<uint8_t> OddBytes(const ParameterBlock& b) {
  std::vector<uint8_t> v(sizeof b + 1);
  std::memcpy(v.data() + 1, &b, sizeof b);
  return v;
}

TEST(ProsthesisController, BlocksHeldAsBytesInitSwapAndCheckLikeBlocks) {
  const std::vector<uint8_t> one = OddBytes(Candidate(1, 15.0f));
  const auto size = static_cast<uint32_t>(sizeof(ParameterBlock));
  ProsthesisController ctl;
  EXPECT_EQ(ctl.Init(one.data() + 1, size, ControllerMode::kTibia), ParameterFault::kNone);
  EXPECT_EQ(std::memcmp(&ctl.active_parameters(), one.data() + 1, size), 0);
  EXPECT_EQ(ctl.Init(one.data() + 1, size - 1, ControllerMode::kTibia), ParameterFault::kBadMagic);
  EXPECT_EQ(ctl.active_parameters().parameter_set_id, 0u);  // the defaults
  ASSERT_EQ(ctl.Init(one.data() + 1, size, ControllerMode::kTibia), ParameterFault::kNone);
  for (int i = 0; i < 1000; ++i) ctl.Step(SensorSample{0.0f, 0.0f, 0.0f}, kPeriodS);
  ASSERT_TRUE(ctl.IsSafeInstant());

  const std::vector<uint8_t> nine = OddBytes(Candidate(9, 12.0f));
  const std::vector<uint8_t> bad = OddBytes(Candidate(3, 55.0f));
  EXPECT_EQ(ctl.CheckParameterImage(nine.data() + 1, size), ParameterFault::kNone);
  EXPECT_EQ(ctl.CheckParameterImage(bad.data() + 1, size), ParameterFault::kKdOutOfRange);
  EXPECT_FALSE(ctl.swap_pending());  // checking requests nothing
  EXPECT_EQ(ctl.RequestParameterSwap(nine.data() + 1, size), ParameterFault::kNone);
  // The pending buffer holds the set waiting: checks do not touch it.
  EXPECT_EQ(ctl.CheckParameterImage(bad.data() + 1, size), ParameterFault::kNotSafeInstant);
  ctl.Step(SensorSample{0.0f, 0.0f, 0.0f}, kPeriodS);
  EXPECT_EQ(ctl.active_parameters().parameter_set_id, 9u);
  EXPECT_EQ(ctl.active_parameters().admittance.k_d_nm_per_rad, 12.0f * kNmPerDegInNmPerRad);
  EXPECT_EQ(ctl.RequestParameterSwap(bad.data() + 1, size), ParameterFault::kKdOutOfRange);
  EXPECT_FALSE(ctl.swap_pending());
  ctl.Step(SensorSample{0.0f, 0.0f, 0.0f}, kPeriodS);
  EXPECT_EQ(ctl.active_parameters().parameter_set_id, 9u);
}

// Inputs with walking content, noise and rare bad values, from a fixed seed.
std::vector<SensorSample> MixedInputs(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  std::uniform_int_distribution<int> rare(0, 4999);
  std::vector<SensorSample> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double t = i * 0.001, w = 2.0 * kPi / kStridePeriodS;
    SensorSample s{static_cast<float>(0.1 * std::sin(w * t)) + noise(rng),
                   static_cast<float>(0.003 * std::sin(w * t + 0.5)) + 0.001f * noise(rng),
                   static_cast<float>(0.3 * w * std::sin(w * t)) + noise(rng)};
    const int r = rare(rng);
    if (r == 0) s.tibia_gyro_rad_per_s = kNaN;
    if (r == 1) s.ankle_angle_rad = std::numeric_limits<float>::infinity();
    if (r == 2) s.motor_position_m = 1.0e30f;
    v[static_cast<size_t>(i)] = s;
  }
  return v;
}

TEST(ProsthesisController, BitwiseDeterministic) {
  const std::vector<SensorSample> in = MixedInputs(200000, 99);
  ProsthesisController a, b;
  a.Init(MakeDefaultParameterBlock(), ControllerMode::kAdmittance);
  b.Init(MakeDefaultParameterBlock(), ControllerMode::kAdmittance);
  std::vector<ControlOutput> first;
  first.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const ControlOutput oa = a.Step(in[i], kPeriodS);
    const ControlOutput ob = b.Step(in[i], kPeriodS);
    ASSERT_EQ(std::memcmp(&oa.motor_position_command_m, &ob.motor_position_command_m, 4 * 4), 0)
        << "step " << i;
    ASSERT_EQ(oa.faults, ob.faults);
    ASSERT_EQ(oa.limit_flags, ob.limit_flags);
    ASSERT_TRUE(AllFinite(oa)) << "step " << i;
    first.push_back(oa);
    if (i % 3000 == 0) {
      a.ClearFaults();
      b.ClearFaults();
    }
  }
  // Init resets everything: a rerun reproduces the first run bit for bit.
  a.Init(MakeDefaultParameterBlock(), ControllerMode::kAdmittance);
  for (size_t i = 0; i < in.size(); ++i) {
    const ControlOutput o = a.Step(in[i], kPeriodS);
    ASSERT_EQ(std::memcmp(&o.motor_position_command_m, &first[i].motor_position_command_m, 16), 0);
    if (i % 3000 == 0) a.ClearFaults();
  }
}

TEST(ProsthesisController, MotorTravelAndRateLimitsAreFlagged) {
  ParameterBlock p = WalkingParameters();
  p.limits.motor_position_max_m = 0.001f;
  SealParameterBlock(&p);
  Walker w(p, ControllerMode::kAdmittance);
  bool clamped = false;
  for (int i = 0; i < 3000; ++i) {
    const ControlOutput o = w.Tick();
    EXPECT_LE(o.motor_position_command_m, 0.001f);
    clamped = clamped || (o.limit_flags & LimitBit(LimitFlag::kMotorPositionClamped));
  }
  EXPECT_TRUE(clamped);
  EXPECT_EQ(w.last.faults, 0u);  // saturation is a limit, not a fault
  // A first sample far from the command the TC wants: the rate limit holds
  // the step to motor_speed_max * period.
  ProsthesisController ctl;
  ctl.Init(MakeDefaultParameterBlock(), ControllerMode::kTibia);
  const ControlOutput o = ctl.Step(SensorSample{0.0f, 0.009f, 0.0f}, kPeriodS);
  const float max_step = SafetyLimits{}.motor_speed_max_m_per_s * kPeriodS;
  EXPECT_NE(o.limit_flags & LimitBit(LimitFlag::kMotorRateClamped), 0);
  EXPECT_NEAR(o.motor_position_command_m, 0.009f - max_step, 1e-7f);
}

TEST(ProsthesisController, CommandStaysInsideTheTravelFromAnyStart) {
  // First sample beyond the travel (25 mm > 20 mm, inside the hard
  // envelope so not a fault): the command is clamped into the travel at once.
  ProsthesisController ctl;
  ctl.Init(MakeDefaultParameterBlock(), ControllerMode::kTibia);
  const ControlOutput o = ctl.Step(SensorSample{0.0f, 0.025f, 0.0f}, kPeriodS);
  EXPECT_EQ(o.faults, 0u);
  EXPECT_LE(o.motor_position_command_m, SafetyLimits{}.motor_position_max_m);
  EXPECT_NE(o.limit_flags & LimitBit(LimitFlag::kMotorPositionClamped), 0);
  // A swap to a narrower travel: the next command is inside the new travel.
  ParameterBlock narrow = MakeDefaultParameterBlock();
  narrow.limits.motor_position_min_m = 0.002f;
  narrow.parameter_set_id = 3;
  SealParameterBlock(&narrow);
  // Standing unloaded: the TC settles near x_g ~ 0.4 mm, below the new
  // minimum travel.
  const SensorSample standing{0.0f, 0.0f, 0.0f};
  for (int i = 0; i < 1000; ++i) ctl.Step(standing, kPeriodS);
  ASSERT_TRUE(ctl.IsSafeInstant());
  ASSERT_LT(ctl.state().last_output.motor_position_command_m, 0.002f);
  ctl.RequestParameterSwap(narrow);
  const ControlOutput n = ctl.Step(standing, kPeriodS);
  EXPECT_EQ(ctl.active_parameters().parameter_set_id, 3u);
  EXPECT_GE(n.motor_position_command_m, 0.002f);
  EXPECT_NE(n.limit_flags & LimitBit(LimitFlag::kMotorPositionClamped), 0);
}

TEST(ProsthesisController, OutputsStayFiniteUnderGarbage) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> kind(0, 5);
  std::uniform_real_distribution<float> any(-1e6f, 1e6f);
  const float specials[] = {kNaN, std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(), 0.0f, 1e-30f};
  auto pick = [&]() { const int k = kind(rng); return k < 5 ? specials[k] : any(rng); };
  ProsthesisController ctl;
  ctl.Init(MakeDefaultParameterBlock(), ControllerMode::kAdmittance);
  for (int i = 0; i < 20000; ++i) {
    const ControlOutput o = ctl.Step(SensorSample{pick(), pick(), pick()}, kPeriodS);
    ASSERT_TRUE(AllFinite(o)) << "step " << i;
    ASSERT_GE(o.motor_position_command_m, SafetyLimits{}.motor_position_min_m);
    ASSERT_LE(o.motor_position_command_m, SafetyLimits{}.motor_position_max_m);
  }
}

}  // namespace
}  // namespace ankletune::controllers
