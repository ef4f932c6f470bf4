// The import map: how a lab recording (C3D, or a CSV table) becomes a
// session (datasets/session.h). One TOML file per lab setup; examples for
// the public recordings live in datasets/example/maps/.
//
//   format = "c3d"                  # "c3d" | "csv" | "nexus" (Vicon Nexus CSV
//                                   # export); default: file extension
//   notes = "Plug-in-Gait overground, 3 AMTI plates"
//   [subject]                       # all optional
//   id = "S1"; mass_kg = 70.0; leg_length_m = 0.92; prosthetic_side = "left"
//   [markers]                       # role = name in the recording (C3D)
//   LASI = "LASIS"
//   [markers.LHEE]                  # CSV: three columns and their unit
//   x = "LeftFoot_x"; y = "LeftFoot_y"; z = "LeftFoot_z"; unit = "m"
//   [axes]                          # session axis = signed lab axis;
//   ml = "+x"; ap = "+y"; vt = "+z" # omitted: detected (import.h)
//   [plates]
//   min_vertical_force_n = 20.0
//   feet = ["auto", "auto", "auto"] # per plate: auto | left | right | none
//   [cop]
//   max_distance_to_foot_m = 0.2    # CSV: drop CoP samples not under the foot
//   [cop.left]                      # CSV: CoP and force columns per foot
//   x = "LeftCOP_x"; y = ...; z = ...; unit = "m"
//   force_x = "LeftGRF_x"; force_y = "LeftGRF_y"; force_z = "LeftGRF_z"
//   # or, a force mat: two CoP columns and force_vertical = "LeftForce"
//   [csv]
//   time_column = "time"; time_unit = "s"
//   speed_columns = ["LeftBeltSpeed", "RightBeltSpeed"]   # m/s, averaged
//   [prosthesis.left]               # CSV: ankle channels of one side
//   ankle_angle = { column = "...", unit = "rad", sign = "plantarflexion_positive", offset = 1.5708 }
//   ankle_moment = { column = "...", unit = "N.m", sign = "plantarflexion_positive" }
//   # Nexus: a Model Output and its component instead of a column; the unit
//   # comes from the export's unit row (deg, N.mm/kg x subject mass, ...)
//   # ankle_angle = { output = "Pat01:LAnkleAngles", component = "X", sign = "dorsiflexion_positive" }
//   [events]
//   source = "recorded"             # recorded (C3D EVENT group) | csv | detect | none
//   file = "trial_event.csv"        # csv: relative to the recording's folder
//   left_foot_strike = "lhs"; right_foot_strike = "rhs"
//   left_toe_off = "lto"; right_toe_off = "rto"
//   speed_m_per_s = 1.2             # top level, optional
//   mos_ap = "treadmill"            # top level, optional: "paper" (default) |
//                                   # "treadmill" (Hof's XcoM_AP, the belt speed
//                                   # added); goes to session.toml mos_ap
//
// Units accepted: length m | mm; angle rad | deg; moment N.m | Nm | N·m |
// Nmm; time s | ms. Signs: angles are stored dorsiflexion-positive and
// moments plantarflexion-positive in a session; a column with the other
// convention is negated. value_SI = sign * (raw + offset) * unit factor.
// Every error is an InputError "map.toml:line:col: key: what was expected".
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "datasets/session.h"

namespace ankletune::datasets {

enum class RecordingFormat { kAuto, kC3d, kCsv, kNexus };
enum class EventSource { kRecorded, kCsv, kDetect, kNone };
enum class PlateFoot { kAuto, kLeft, kRight, kNone };

// A session axis as a signed lab axis: session[ml] = sign * lab[axis].
struct SignedAxis {
  int lab_axis = 0;    // 0 x, 1 y, 2 z
  double sign = 1.0;
};
struct AxisMap {
  SignedAxis ml{0, 1.0}, ap{1, 1.0}, vt{2, 1.0};
  // Whether this is a proper rotation (right-handed, each lab axis once).
  bool IsValid(std::string* error) const;
  std::string ToString() const;   // "ml=+x ap=+y vt=+z"
};

// One numeric CSV column with its unit and sign convention, or (Nexus) one
// Model Output component, whose unit the export's unit row gives.
struct ColumnChannel {
  std::string column;
  std::string output;            // Nexus Model Output ("Pat01:LAnkleAngles"); column empty
  std::string component = "X";   // its component
  double to_si = 1.0;
  double sign = 1.0;
  double offset = 0.0;  // added to the raw value before scaling
  bool present() const { return !column.empty(); }
  double ToSi(double raw) const { return sign * (raw + offset) * to_si; }
};

struct CsvMarkerColumns {
  std::string name;                      // marker name in the session
  std::array<std::string, 3> lab_xyz;    // lab-axis columns
  double to_m = 1.0;
};

struct CsvCopColumns {
  // CoP columns; a force mat's 2-D CoP leaves its lab vertical axis empty
  // (read as 0: only the horizontal CoP is used).
  std::array<std::string, 3> lab_xyz;
  std::array<std::string, 3> force_lab_xyz;   // ground reaction force, N
  // Instead of force_x/y/z: the vertical force alone (N, the reaction,
  // positive up), what a force mat gives.
  std::string force_vertical;
  double to_m = 1.0;
  bool present() const { return !lab_xyz[0].empty() || !lab_xyz[1].empty() || !lab_xyz[2].empty(); }
};

struct CsvAnkleColumns {
  ColumnChannel angle;    // to rad, dorsiflexion positive
  ColumnChannel moment;   // to N·m, plantarflexion positive
};

struct ImportMap {
  std::string path;  // for messages
  RecordingFormat format = RecordingFormat::kAuto;
  std::string notes;

  SubjectInfo subject;
  bool subject_id_given = false, mass_given = false, leg_length_given = false,
       side_given = false;

  std::map<std::string, std::string> marker_names;           // C3D: role -> label
  std::map<std::string, CsvMarkerColumns> csv_markers;       // CSV: role -> columns

  std::optional<AxisMap> axes;  // absent: detected
  std::optional<double> speed_m_per_s;
  std::optional<std::string> mos_ap;   // "paper" | "treadmill"

  double min_vertical_force_n = 20.0;
  std::vector<PlateFoot> plate_feet;   // per plate; missing entries = auto

  std::string time_column = "time";
  double time_to_s = 1.0;
  std::vector<std::string> speed_columns;
  CsvCopColumns cop[2];                // indexed by Side
  // CSV: a foot's CoP farther than this (horizontally) from its heel-toe
  // markers is not that foot's CoP (a combined or corrupt sample): NaN,
  // counted in the report. Unset: kept.
  std::optional<double> max_cop_to_foot_m;
  std::optional<CsvAnkleColumns> ankle[2];

  EventSource events = EventSource::kRecorded;
  std::string events_file;
  std::string event_columns[2][2];     // [side][0 strike, 1 toe-off]
};

// Parses a map; throws InputError naming file:line:column and the key.
ImportMap ParseImportMap(const std::string& toml_text, const std::string& name);
ImportMap ReadImportMap(const std::filesystem::path& path);

// "+x" -> {0, +1}; throws InputError (with `where`) otherwise.
SignedAxis ParseSignedAxis(const std::string& text, const std::string& where);

}  // namespace ankletune::datasets
