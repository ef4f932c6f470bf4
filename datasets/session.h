// The in-memory session: what a lab records in one walking trial.
//
// A session on disk is a directory (DESIGN.md, "Data model"):
//   session.toml    subject, controller, terrain, speed, rates, marker map
//   prosthesis.csv  100 Hz: time, ankle angle, motor position, moment, gyro
//   markers.csv     100 Hz: pelvis (LASI RASI LPSI RPSI) and heel/toe markers
//   cop.csv         force mat, e.g. 65 Hz: per-foot CoP ML/AP, vertical force
//   events.csv      optional: recorded gait events (C3D imports, simulations)
// Files use deg, mm, N·m, N·m/deg, kN/m; these structs hold SI (rad, m, N·m,
// N·m/rad, N/m), converted by datasets/session_io only.
// Axes: x = mediolateral (ML), y = anteroposterior (AP), z = vertical (VT).
// A missing sample (marker occlusion, unloaded foot's CoP) is NaN here and an
// empty cell in the file, never a zero.
#pragma once

#include <array>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ankletune::datasets {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class Side { kLeft, kRight };
enum class ControllerKind { kTibia, kAdmittance, kNone };

// Marker roles used throughout; session.toml maps each role to the name the
// recording uses (e.g. "LASI" -> "LASIS").
inline constexpr std::array<const char*, 8> kMarkerRoles = {
    "LASI", "RASI", "LPSI", "RPSI", "LHEE", "RHEE", "LTOE", "RTOE"};

struct SubjectInfo {
  std::string id = "S1";
  double mass_kg = 59.0;
  double leg_length_m = 0.9;
  Side prosthetic_side = Side::kLeft;
};

struct ControllerInfo {
  ControllerKind kind = ControllerKind::kTibia;
  double k_d_nm_per_rad = 0.0;     // AC desired stiffness K_d (file: N·m/deg)
  double feedback_gain_k = 0.45;   // AC feedback gain K (dimensionless, eq. 10)
  double b_d_nms_per_rad = 0.0;    // AC damping B_d (file: N·m·s/deg)
};

struct TerrainInfo {
  // Vertical stiffness of each belt; +inf means rigid (file: "rigid" or kN/m).
  double k_left_n_per_m = std::numeric_limits<double>::infinity();
  double k_right_n_per_m = std::numeric_limits<double>::infinity();
};

struct SessionMeta {
  SubjectInfo subject;
  ControllerInfo controller;
  TerrainInfo terrain;
  double speed_m_per_s = 0.65;
  double prosthesis_rate_hz = 100.0;
  double marker_rate_hz = 100.0;
  double cop_rate_hz = 65.0;
  std::map<std::string, std::string> marker_map;  // role -> column name stem
  std::string source = "recorded";   // recorded | simulated | synthetic | imported
  std::string notes;
  // Keys whose value no recording, map or flag gave ("subject.mass_kg",
  // "subject.leg_length_m", "subject.prosthetic_side", "speed_m_per_s"):
  // session.toml `assumed = [...]`, so a reader of the results can tell.
  std::vector<std::string> assumed;
  // XcoM_AP of the margins of stability (gait/com.h XcomApForm): "paper"
  // (eq. 6 in the lab frame, the default) or "treadmill" (Hof: the belt
  // speed, speed_m_per_s, added to the CoM velocity).
  std::string mos_ap = "paper";
};

// prosthesis.csv: time_s, ankle_angle_deg, motor_position_mm, ankle_moment_nm,
// tibia_gyro_deg_per_s (gyro = sagittal tibia angular velocity).
struct ProsthesisLog {
  std::vector<double> time_s;
  std::vector<double> ankle_angle_rad;       // dorsiflexion positive
  std::vector<double> motor_position_m;
  std::vector<double> ankle_moment_nm;       // plantarflexion moment positive
  std::vector<double> tibia_gyro_rad_per_s;
  size_t size() const { return time_s.size(); }
};

struct Vec3 {
  double x = kNaN, y = kNaN, z = kNaN;
};

// markers.csv: time_s, then <name>_x_mm, <name>_y_mm, <name>_z_mm per marker.
struct MarkerTrajectory {
  std::string name;            // column stem in the file
  std::vector<Vec3> position_m;  // NaN components where occluded
};

struct MarkerSet {
  std::vector<double> time_s;
  std::vector<MarkerTrajectory> markers;
  // Finds a marker by its file name; nullptr if absent.
  const MarkerTrajectory* Find(const std::string& name) const;
  MarkerTrajectory* Find(const std::string& name);
  size_t size() const { return time_s.size(); }
};

// cop.csv: time_s, left_cop_ml_mm, left_cop_ap_mm, left_force_vt_n,
//          right_cop_ml_mm, right_cop_ap_mm, right_force_vt_n.
struct FootCop {
  std::vector<double> cop_ml_m;   // NaN when the foot is unloaded
  std::vector<double> cop_ap_m;
  std::vector<double> force_vt_n;
};
struct CopTrack {
  std::vector<double> time_s;
  FootCop left, right;
  size_t size() const { return time_s.size(); }
};

enum class EventKind { kFootStrike, kToeOff };
// events.csv: time_s, side (left|right), kind (foot_strike|toe_off).
struct GaitEvent {
  double time_s = 0.0;
  Side side = Side::kLeft;
  EventKind kind = EventKind::kFootStrike;
};

// A run of consecutive frames where a marker is missing (any of x, y, z NaN).
struct MarkerGap {
  std::string marker;         // column stem in the file
  size_t start_frame = 0;     // index of the first missing frame
  size_t length_frames = 0;
  double start_time_s = 0.0;  // time of the first missing frame
};

// What gap filling did (datasets/gap_fill.h): gaps filled by cubic
// interpolation, and gaps left NaN (too long, or at the start or end of the
// recording) that later analysis uses to exclude the strides they touch.
struct GapReport {
  std::vector<MarkerGap> filled;
  std::vector<MarkerGap> left;
  size_t frames_filled() const;
  size_t frames_left() const;
};

struct Session {
  SessionMeta meta;
  ProsthesisLog prosthesis;   // may be empty for non-prosthetic recordings
  MarkerSet markers;
  CopTrack cop;
  std::vector<GaitEvent> recorded_events;  // from events.csv, if present
  // Filled by ReadSession: marker gaps filled and left (empty when the
  // session was built in memory or read with gap filling off).
  GapReport marker_gaps;

  // The marker for a role through meta.marker_map (identity if unmapped);
  // nullptr if the session has no such marker.
  const MarkerTrajectory* MarkerForRole(const std::string& role) const;
};

const char* ToString(Side side);
const char* ToString(ControllerKind kind);
const char* ToString(EventKind kind);

}  // namespace ankletune::datasets
