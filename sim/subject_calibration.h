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
// The calibration is applied by SimulationConfig::MakeParameterBlock() when
// no parameter image is given; an image (e.g. from deploy/) is run as is.
#pragma once

#include "controllers/parameter_block.h"

namespace ankletune::sim {

struct SubjectCalibration {
  // Reference angle (deg, dorsiflexion positive) of the calibrated gait LUT.
  double stance_angle_deg = 4.0;    // from heel strike to stance_end_percent
  double swing_angle_deg = 4.0;     // from swing_start_percent to 92 %
  double stance_end_percent = 30.0;
  double swing_start_percent = 42.0;
  // The estimator's L_s (eq. (4)) at this walker's 0.65 m/s pace.
  double ssp_stride_length_m = 1.5;
  double phase_offset_rad = 0.0;
};

// Writes the calibrated reference into the gait LUT (same axes as the
// default table: gait percent 0..100, L_n 0..1.5; the reference does not
// depend on L_n).
void FillCalibratedGaitLut(const SubjectCalibration& calibration, controllers::Lut2d* gait_lut);

// Applies the calibration to a block's tibia config and gait LUT (the
// caller seals it).
void ApplySubjectCalibration(const SubjectCalibration& calibration,
                             controllers::ParameterBlock* block);

}  // namespace ankletune::sim
