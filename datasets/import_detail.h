// Pieces the C3D and CSV import paths share (datasets/import.h); not part of
// the datasets/ interface.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "datasets/column_map.h"
#include "datasets/import.h"
#include "datasets/session.h"

namespace ankletune::datasets::import_detail {

inline constexpr double kOvergroundMinTravel_m = 0.5;  // pelvis net travel: overground

using RoleMap = std::map<std::string, std::string>;

inline double Component(const Vec3& v, int axis) { return axis == 0 ? v.x : axis == 1 ? v.y : v.z; }
inline bool Valid(const Vec3& v) { return !std::isnan(v.x) && !std::isnan(v.y) && !std::isnan(v.z); }
// Lab -> session coordinates.
Vec3 ToSession(const Vec3& lab, const AxisMap& a);
std::string Lower(std::string s);
double Median(std::vector<double> v);  // of the non-NaN values; NaN if none
// Names a role may go by in common marker sets, after the map's own name.
std::vector<std::string> Candidates(const std::string& role);
// Pelvis centroid of one frame (mean of the pelvis markers present).
Vec3 PelvisCentroid(const MarkerSet& m, const RoleMap& roles, size_t i);
const MarkerTrajectory* RoleMarker(const MarkerSet& m, const RoleMap& roles, const char* role);
// Horizontal distance from p to segment a-b (b may be invalid: point a).
double DistanceToSegment(double px, double py, const Vec3& a, const Vec3& b);

// Step 1 of import.h: each role's name in the recording, the map's name
// (which must be found: else an InputError naming the map key and
// `where`, the recording's list of names) or else the first of Candidates
// that `has`; roles without one go to report->missing_roles. Sets
// report->markers; throws when no role was found.
RoleMap FindRoles(const ImportMap& map, const std::function<bool(const std::string&)>& has,
                  const std::string& file, const std::string& where, ImportReport* report);
// Lab-frame markers converted to session axes.
void MarkersToSession(const MarkerSet& lab, const AxisMap& axes, MarkerSet* out);
// Step 2 of import.h: the map's axes, else those DetectAxes finds with
// `vertical` as the lab's up axis (recorded in the report); the markers in
// session axes and the role map go into s. Returns the axes used.
AxisMap SessionMarkers(const MarkerSet& lab, const RoleMap& roles, const ImportMap& map,
                       SignedAxis vertical, Session* s, ImportReport* report);
// Step 3-4 of import.h: plate contacts -> CoP per foot (C3D).
void BuildCop(const std::vector<std::vector<Vec3>>& cop, const std::vector<std::vector<double>>& fz,
              const std::vector<PlateFoot>& fixed, const MarkerSet& m, const RoleMap& roles,
              bool treadmill, const std::vector<double>& time, Session* s, ImportReport* report);
// What the recording itself gave (C3D PROCESSING group).
struct FromRecording {
  bool mass = false, leg_length = false;
};
// Session metadata common to both paths (step 7 of import.h); records what
// was assumed in s->meta.assumed and the report.
void FinishMeta(Session* s, const ImportMap& map, double rate_hz, const ImportOptions& options,
                const FromRecording& recorded, ImportReport* report);
// Step 6 of import.h. `belt_speed` (CSV belt columns) NaN when absent.
void FinishSpeed(Session* s, const ImportMap& map, const ImportOptions& options, double belt_speed,
                 const RoleMap& roles, bool treadmill, ImportReport* report);
// Whether the pelvis stays within kOvergroundMinTravel_m (session axes).
bool IsTreadmill(const MarkerSet& session_markers, const RoleMap& roles);
// The ankle channels of the map for the analysed side (--ankle-side, else
// s's prosthetic side: call after FinishMeta), or nullptr (with a note when
// the map has them for the other side only).
const CsvAnkleColumns* AnkleChannels(const Session& s, const ImportMap& map, const ImportOptions& options,
                                     Side* side, ImportReport* report);
// Ankle channels of one side -> prosthesis.csv (both paths):
//   angle_rad = a.angle.ToSi(raw), moment_Nm = a.moment.ToSi(raw)
// (dorsiflexion-positive angle, plantarflexion-positive moment); motor
// position and gyro NaN, as for a biological ankle (controller "none").
// `angle_name` / `moment_name` name the sources in the report note.
void FillAnkle(Session* s, Side side, const std::vector<double>& time_s,
               const std::vector<double>& angle_raw, const std::vector<double>& moment_raw,
               const CsvAnkleColumns& a, const std::string& angle_name, const std::string& moment_name,
               ImportReport* report);
void SortEvents(std::vector<GaitEvent>* e);
std::vector<GaitEvent> EventsFromCsv(const std::filesystem::path& path, const ImportMap& map);

// Plausibility of the imported session (import.h step 8): sampling rate,
// leg (pelvis-to-heel) length, walking speed and foot marker spacing each in
// a human range, else an InputError naming `file`, the value and the likely
// unit mistake (time in ms declared s, mm declared m).
void CheckPlausible(const Session& s, const std::string& file);
// Time-stamp gaps of a clock (steps longer than 1.5 median steps) as one
// report note with their count, longest length and the first few.
void ReportTimeGaps(const std::vector<double>& time_s, const std::string& what, ImportReport* report);

}  // namespace ankletune::datasets::import_detail
