// Unit conversions at the file boundary, in one place.
//
// Files speak the units of DESIGN.md (deg, mm, N·m, N·m/deg, kN/m, s); the
// code works in SI (rad, m, N·m, N·m/rad, N/m, s). Readers convert on the way
// in, writers on the way out, and nothing else converts.
#pragma once

namespace ankletune::datasets::units {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr double kGravity_m_per_s2 = 9.81;

constexpr double DegToRad(double deg) { return deg * kRadPerDeg; }
constexpr double RadToDeg(double rad) { return rad * kDegPerRad; }
constexpr double MmToM(double mm) { return mm * 1e-3; }
constexpr double MToMm(double m) { return m * 1e3; }
// Stiffness: N·m/deg ↔ N·m/rad (1 N·m/deg = 57.2958 N·m/rad).
constexpr double NmPerDegToNmPerRad(double v) { return v * kDegPerRad; }
constexpr double NmPerRadToNmPerDeg(double v) { return v * kRadPerDeg; }
// Damping: N·m·s/deg ↔ N·m·s/rad.
constexpr double NmsPerDegToNmsPerRad(double v) { return v * kDegPerRad; }
constexpr double NmsPerRadToNmsPerDeg(double v) { return v * kRadPerDeg; }
// Terrain stiffness: kN/m ↔ N/m.
constexpr double KnPerMToNPerM(double v) { return v * 1e3; }
constexpr double NPerMToKnPerM(double v) { return v * 1e-3; }

}  // namespace ankletune::datasets::units
