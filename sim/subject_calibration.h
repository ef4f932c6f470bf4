// The prosthesis settings a clinician would fit for the simulated subject:
// the tibia controller's subject-specific fields and its gait LUT, chosen
// for this walker's shank motion the way they are chosen for a person (the
// paper's Methods, "Tibia Controller", eqs. (1)-(4): the gait LUT reference
// q_g = f(gait percent, L_n) and the self-selected stride length that
// normalises L_n).
//
// Why a subject calibration at all: the default gait LUT
// (controllers/tibia_controller.cpp) is a healthy ankle's trajectory on the
// phase of a human tibia. This walker's tibia phase plane is not a human's
// (its stance ends near 35-55 % of the estimated phase, not 60 %), and on
// its phase the default reference dorsiflexes to +10 deg in mid stance and
// plantarflexes to -15 deg at the estimated "push-off", which here falls in
// early swing: the foot swung toes down and landed on the toes, and the
// stance ankle rode its 15 deg stop. The calibrated reference is what a
// clinician sets for a cautious user: a slightly plantarflexed stance
// equilibrium, held flat through the part of stance where quasi-stiffness is
// measured, and a dorsiflexed swing for toe clearance and heel-first
// landing. L_n is normalised by this walker's own L_s at its pace, so the
// stride-length blend (eq. (3)) is near a = 0 in steady walking.
//
// The healthy reference, re-indexed (`reference = kHealthyPhaseMapped`,
// `[controller] gait_reference = "healthy"`): the default table's healthy
// trajectory (heel-strike plantarflexion, +10 deg stance dorsiflexion,
// -15 deg push-off at toe-off, swing return, excursions scaled by L_n),
// its gait-percent axis re-indexed through this walker's measured phase map
// (`phase_map`, printed by examples/sim_status): the entry at estimated
// percent p is the healthy angle at the stride percent the walker is at
// when the estimate reads p, so push-off falls in the walker's double
// support as in a person's. The shape is the default table's; only the
// phase axis is fitted. It is not the default: on this walker it falls
// within 200 strides (sim/README.md, "Status against issue 21").
//
// The calibration is applied by SimulationConfig::MakeParameterBlock() when
// no parameter image is given; an image (e.g. from deploy/) is run as is.
#pragma once

#include "controllers/parameter_block.h"

namespace ankletune::sim {

// One knot of the phase map: when the TC's estimate reads
// estimated_percent, the walker is at stride_percent of its stride (from
// the prosthetic heel strike; values outside 0-100 wrap).
struct PhaseMapKnot {
  double estimated_percent;
  double stride_percent;
};

enum class GaitReference {
  kWalkerStance,        // the flat stance / swing reference below
  kHealthyPhaseMapped,  // the default healthy table on the walker's phase map
};

struct SubjectCalibration {
  GaitReference reference = GaitReference::kWalkerStance;
  // Reference angle (deg, dorsiflexion positive) of the calibrated gait LUT.
  double stance_angle_deg = 4.0;    // from heel strike to stance_end_percent
  double swing_angle_deg = 4.0;     // from swing_start_percent to 92 %
  double stance_end_percent = 30.0;
  double swing_start_percent = 42.0;
  // The estimator's L_s (eq. (4)) at this walker's 0.65 m/s pace.
  double ssp_stride_length_m = 1.5;
  double phase_offset_rad = 0.0;
  // kHealthyPhaseMapped: the walker's phase map, piecewise linear between
  // knots, estimated percent rising from 0 to 100 (stride percent rising,
  // wrapping at 100). Measured with examples/sim_status (TC, rigid, seed 1,
  // healthy reference): the estimate reads about 4 % at heel strike, 35 %
  // near the stance dorsiflexion peak, 42 % at toe-off.
  static constexpr int kMaxKnots = 16;
  PhaseMapKnot phase_map[kMaxKnots] = {{0.0, -3.0},  {5.0, 8.0},   {9.0, 20.0},  {15.0, 30.0},
                                       {22.0, 35.0}, {31.0, 40.0}, {35.0, 45.0}, {38.0, 52.0},
                                       {42.0, 61.0}, {48.0, 70.0}, {58.0, 80.0}, {79.0, 90.0},
                                       {89.0, 95.0}, {100.0, 97.0}};
  int phase_map_knots = 14;
};

// The stride percent (in [0, 100)) at estimated percent p on the
// calibration's phase map (clamped to the first and last knot).
double StridePercentAtEstimate(const SubjectCalibration& calibration, double estimated_percent);

// Writes the calibrated reference into the gait LUT (same axes as the
// default table: gait percent 0..100, L_n 0..1.5). kWalkerStance does not
// depend on L_n; kHealthyPhaseMapped's entry (p, L_n) is the default
// table's at (StridePercentAtEstimate(p), L_n).
void FillCalibratedGaitLut(const SubjectCalibration& calibration, controllers::Lut2d* gait_lut);

// Applies the calibration to a block's tibia config and gait LUT (the
// caller seals it).
void ApplySubjectCalibration(const SubjectCalibration& calibration,
                             controllers::ParameterBlock* block);

}  // namespace ankletune::sim
