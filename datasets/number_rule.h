// The one rule every reader applies to a number it reads (CSV cells, TOML
// keys, JSON values, C3D samples, import maps): finite, and inside the
// physically plausible range of its quantity, in the file's own unit.
//
//   if (auto r = PlausibleRangeOf("moment_nm")) ...     // [-1e4, 1e4] N·m
//   RequireNumber(v, "1e300", "sweep.csv:500:4", "column 'moment_nm'", *r);
//   -> InputError "sweep.csv:500:4: column 'moment_nm': 1e300 is outside the
//      plausible range -10000..10000 N·m"
//
// Ranges are deliberately wide (a gross unit slip or a corrupt cell, not a
// clinical limit): each format's own validator keeps its tighter checks.
// NaN and empty cells are not this rule's business: each format says where
// they are allowed (an occluded marker, an unloaded force plate).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ankletune::datasets {

struct PlausibleRange {
  double min = 0.0;
  double max = 0.0;
  std::string_view unit;  // as in the file: "deg", "mm", "N·m", ...
};

// By the unit suffix of a column or key name (time_s, ankle_angle_deg,
// LASI_x_mm, moment_nm, force_vt_n, tibia_gyro_deg_per_s, k_d_nm_per_deg,
// terrain_kn_per_m, markers_hz, mass_kg, ...). nullopt for a name whose unit
// the suffix does not tell.
std::optional<PlausibleRange> PlausibleRangeOf(std::string_view name);

// A number for a message: at most 6 significant digits, exponent form for
// big or small magnitudes ("1e+300", never 300 digits).
std::string CompactNumber(double v);

// Empty if `v` passes, else why not: "is not finite" or "is outside the
// plausible range LO..HI UNIT". NaN counts as not finite.
std::string NumberProblem(double v, const std::optional<PlausibleRange>& range);

// Throws InputError "<where>: <what>: <as_written> <problem>" unless `v` passes.
// `as_written` is the text of the file; empty: CompactNumber(v).
void RequireNumber(double v, std::string_view as_written, const std::string& where,
                   const std::string& what, const std::optional<PlausibleRange>& range);

}  // namespace ankletune::datasets
