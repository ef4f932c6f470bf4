// Field table of the parameter block (see parameter_fields.h).
#include "deploy/parameter_fields.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "datasets/units.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;
namespace u = ankletune::datasets::units;
namespace {

double Same(double v) { return v; }
double RadToDeg(double v) { return u::RadToDeg(v); }
double DegToRad(double v) { return u::DegToRad(v); }
double MToMm(double v) { return u::MToMm(v); }
double MmToM(double v) { return u::MmToM(v); }
double StiffToFile(double v) { return u::NmPerRadToNmPerDeg(v); }
double StiffFromFile(double v) { return u::NmPerDegToNmPerRad(v); }
double DampToFile(double v) { return u::NmsPerRadToNmsPerDeg(v); }
double DampFromFile(double v) { return u::NmsPerDegToNmsPerRad(v); }

constexpr size_t kAc = offsetof(c::ParameterBlock, admittance);
constexpr size_t kTc = offsetof(c::ParameterBlock, tibia);
constexpr size_t kLim = offsetof(c::ParameterBlock, limits);

}  // namespace

const std::vector<ScalarField>& ScalarFields() {
  using A = c::AdmittanceConfig;
  using T = c::TibiaConfig;
  using L = c::SafetyLimits;
  static const std::vector<ScalarField> fields = {
      {"admittance", "k_d_nm_per_deg", "N·m/deg", kAc + offsetof(A, k_d_nm_per_rad), StiffToFile,
       StiffFromFile},
      {"admittance", "feedback_gain_k_mm_per_deg", "mm/deg", kAc + offsetof(A, feedback_gain_k),
       Same, Same},
      {"admittance", "b_d_nms_per_deg", "N·m·s/deg", kAc + offsetof(A, b_d_nms_per_rad),
       DampToFile, DampFromFile},
      {"admittance", "i_d_kgm2", "kg·m²", kAc + offsetof(A, i_d_kgm2), Same, Same},
      {"tibia", "gyro_drift_time_constant_s", "s", kTc + offsetof(T, gyro_drift_time_constant_s),
       Same, Same},
      {"tibia", "amplitude_time_constant_s", "s", kTc + offsetof(T, amplitude_time_constant_s),
       Same, Same},
      {"tibia", "phase_offset_deg", "deg", kTc + offsetof(T, phase_offset_rad), RadToDeg,
       DegToRad},
      {"tibia", "leg_length_mm", "mm", kTc + offsetof(T, leg_length_m), MToMm, MmToM},
      {"tibia", "ssp_stride_length_mm", "mm", kTc + offsetof(T, ssp_stride_length_m), MToMm,
       MmToM},
      {"tibia", "moment_feedback_gain_mm_per_nm", "mm/(N·m)",
       kTc + offsetof(T, moment_feedback_gain_m_per_nm), MToMm, MmToM},
      {"tibia", "min_angle_amplitude_deg", "deg", kTc + offsetof(T, min_angle_amplitude_rad),
       RadToDeg, DegToRad},
      {"tibia", "min_rate_amplitude_deg_per_s", "deg/s",
       kTc + offsetof(T, min_rate_amplitude_rad_per_s), RadToDeg, DegToRad},
      {"tibia", "standstill_gyro_deg_per_s", "deg/s", kTc + offsetof(T, standstill_gyro_rad_per_s),
       RadToDeg, DegToRad},
      {"tibia", "standstill_time_s", "s", kTc + offsetof(T, standstill_time_s), Same, Same},
      {"tibia", "swing_start_percent", "%", kTc + offsetof(T, swing_start_percent), Same, Same},
      {"tibia", "swing_end_percent", "%", kTc + offsetof(T, swing_end_percent), Same, Same},
      {"limits", "motor_position_min_mm", "mm", kLim + offsetof(L, motor_position_min_m), MToMm,
       MmToM},
      {"limits", "motor_position_max_mm", "mm", kLim + offsetof(L, motor_position_max_m), MToMm,
       MmToM},
      {"limits", "motor_speed_max_mm_per_s", "mm/s", kLim + offsetof(L, motor_speed_max_m_per_s),
       MToMm, MmToM},
      {"limits", "ankle_angle_min_deg", "deg", kLim + offsetof(L, ankle_angle_min_rad), RadToDeg,
       DegToRad},
      {"limits", "ankle_angle_max_deg", "deg", kLim + offsetof(L, ankle_angle_max_rad), RadToDeg,
       DegToRad},
      {"limits", "gyro_max_deg_per_s", "deg/s", kLim + offsetof(L, gyro_max_rad_per_s), RadToDeg,
       DegToRad},
      {"limits", "swap_moment_max_nm", "N·m", kLim + offsetof(L, swap_moment_max_nm), Same, Same},
  };
  return fields;
}

const std::vector<TableSpec>& TableSpecs() {
  static const AxisSpec kMotor{"motor_position_mm", "mm", MToMm, MmToM};
  static const AxisSpec kAngle{"ankle_angle_deg", "deg", RadToDeg, DegToRad};
  static const AxisSpec kMoment{"moment_nm", "N·m", Same, Same};
  static const AxisSpec kPercent{"gait_percent", "%", Same, Same};
  static const AxisSpec kStride{"stride_length_normalised", "1", Same, Same};
  static const AxisSpec kNone{"", "", Same, Same};
  static const std::vector<TableSpec> specs = {
      {"lut1", "moment_nm", "N·m", Same, Same, kMotor, kAngle, true},
      {"lut2", "ankle_angle_deg", "deg", RadToDeg, DegToRad, kMotor, kNone, false},
      {"lut3", "motor_position_mm", "mm", MToMm, MmToM, kAngle, kMoment, true},
      {"gait_lut", "ankle_angle_deg", "deg", RadToDeg, DegToRad, kPercent, kStride, true},
  };
  return specs;
}

float GetScalar(const c::ParameterBlock& block, const ScalarField& field) {
  float v;
  std::memcpy(&v, reinterpret_cast<const unsigned char*>(&block) + field.offset, sizeof v);
  return v;
}

void SetScalar(c::ParameterBlock* block, const ScalarField& field, float value) {
  std::memcpy(reinterpret_cast<unsigned char*>(block) + field.offset, &value, sizeof value);
}

TableRef GetTable(c::ParameterBlock* b, const TableSpec& spec) {
  const std::string name = spec.name;
  c::Lut2d* t = nullptr;
  if (name == "lut1") t = &b->lut1;
  if (name == "lut3") t = &b->lut3;
  if (name == "gait_lut") t = &b->gait_lut;
  if (t != nullptr) {
    return {&t->x, &t->y, t->values, c::kLutMaxNodes * c::kLutMaxNodes};
  }
  return {&b->lut2.x, nullptr, b->lut2.values, c::kLutMaxNodes};
}

int TableValueCount(const c::ParameterBlock& block, const TableSpec& spec) {
  TableRef t = GetTable(const_cast<c::ParameterBlock*>(&block), spec);
  const int nx = t.x->count;
  const int ny = t.y != nullptr ? t.y->count : 1;
  const int n = nx * ny;
  return n < 0 ? 0 : (n > t.capacity ? t.capacity : n);
}

double ReadableValue(float si, UnitConversion to_file, UnitConversion from_file) {
  const double exact = to_file(static_cast<double>(si));
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, exact);
    const double d = std::strtod(buf, nullptr);
    if (static_cast<float>(from_file(d)) == si) return d;
  }
  return exact;
}

std::string FormatNumber(double value) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", value);
  return buf;
}

}  // namespace ankletune::deploy
