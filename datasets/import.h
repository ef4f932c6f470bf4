// Importing lab recordings into sessions: a C3D file (datasets/c3d_reader.h,
// datasets/force_plate.h), a Vicon Nexus CSV export (datasets/nexus_csv.h;
// its Devices plates averaged per camera frame as a C3D plate) or a CSV
// table, through an import map (datasets/column_map.h).
//
//   ImportMap map = ReadImportMap("maps/pig.toml");
//   ImportReport report;
//   Session s = ImportRecording("walk.c3d", map, &report);
//   WriteSession("sessions/walk", s);                  // datasets/session_io.h
//
// What the import does, in order:
//  1. Markers: each role (LASI ... RTOE) found under its mapped name (or the
//     role name itself, or LASIS-style and LMT2 toe alternatives); kept under
//     the recording's name with Session::meta.marker_map role -> name.
//  2. Axes: lab -> session (x ML, y AP, z VT) from the map, or detected:
//     VT from POINT:Y_SCREEN (the screen's up axis; +z when absent), AP as
//     the direction of progression — the pelvis centroid's net horizontal
//     displacement when it exceeds 0.5 m (overground), otherwise the mean
//     heel-to-toe direction of both feet (treadmill) — snapped to the nearest
//     signed lab axis, and ML = AP × VT (positive to the right).
//  3. Plates: each contact (a run of frames with vertical force above the
//     threshold) is assigned to the foot whose heel-toe segment is nearest
//     to the CoP. A contact during which each foot is nearest for at least
//     max(kBothFeetMinFrames, 10 % of the contact) frames was touched by
//     both feet (a foot on both belts, or both feet on one belt, of a split
//     treadmill): it is split frame by frame, each frame going to the one
//     foot whose heel-toe segment the CoP lies under (within kUnderFoot_m);
//     a frame whose CoP is under both feet or neither is dropped (no CoP,
//     force NaN for both feet) and reported with its time and why. A map
//     may fix a plate to a foot.
//  4. CoP per foot at the point rate: the force-weighted mean of the plates
//     assigned to it (a foot on two plates); NaN where unloaded.
//  5. Events: the C3D EVENT group (Left/Right × Foot Strike/Foot Off), an
//     events CSV with one column of times per side and kind, none, or left
//     for detection at analysis time (gait/events.h; datasets/ may not call
//     gait/).
//  6. Speed: --speed, else the map's value, else the median of the CSV's
//     belt-speed columns, else (both paths) the pelvis' mean AP speed
//     (overground), else the median AP speed of the loaded foot's heel
//     (treadmill: the belt speed).
//  7. Subject: each of mass, leg length and prosthetic side from the flag,
//     else the map, else the recording (C3D PROCESSING BODYMASS,
//     L/RLEGLENGTH); a value none of them gives keeps the session default
//     and is listed in ImportReport::assumed and session.toml `assumed`.
//  8. Plausibility: sampling rate, pelvis height above the heels, heel-toe
//     marker distance and walking speed in human ranges, else an InputError
//     naming the likely unit mistake (time in ms declared s, mm declared m);
//     CSV time-stamp gaps reported with their lengths.
// Errors are InputError naming the file and what was missing or invalid.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "datasets/c3d_reader.h"
#include "datasets/column_map.h"
#include "datasets/csv_table.h"
#include "datasets/nexus_csv.h"
#include "datasets/session.h"

namespace ankletune::datasets {

inline constexpr size_t kBothFeetMinFrames = 5;

struct PlateContact {
  size_t plate = 0;           // 0-based
  double start_s = 0.0, end_s = 0.0;
  size_t frames = 0;
  std::string foot;           // "left", "right", "split", "both (left out)", "none"
  double peak_force_n = 0.0;
  // Frames given to each foot and dropped for both (sum: frames).
  size_t frames_left = 0, frames_right = 0, frames_dropped = 0;
};

struct ImportReport {
  std::string axes;                  // "ml=+x ap=+y vt=+z"
  bool axes_detected = false;
  std::string axes_reason;           // how they were detected
  std::map<std::string, std::string> markers;  // role -> name found
  std::vector<std::string> missing_roles;
  std::vector<PlateContact> contacts;
  size_t contacts_left_out = 0;
  double speed_m_per_s = 0.0;
  std::string speed_source;
  size_t events = 0;
  // Values no recording, map or flag gave, as "key = value (why)": also in
  // session.toml `assumed` (SessionMeta::assumed).
  std::vector<std::string> assumed;
  size_t time_gaps = 0;              // time-stamp gaps (> 1.5 steps), CSV
  double longest_time_gap_s = 0.0;
  std::vector<std::string> notes;    // everything worth telling the user
  std::string Summary() const;       // multi-line, for the CLI
};

struct ImportOptions {
  // Which side's ankle channels of a CSV fill Session::prosthesis (the CSV
  // map may name both), and the side analyses treat as prosthetic; default:
  // the map's subject.prosthetic_side.
  std::optional<Side> ankle_side;
  // Command-line values; each overrides the map and the recording.
  std::optional<double> mass_kg, leg_length_m, speed_m_per_s;
};

Session ImportC3d(const c3d::File& file, const ImportMap& map, ImportReport* report = nullptr,
                  const ImportOptions& options = {});
// `data_dir` resolves the map's events file.
Session ImportCsvTable(const CsvTable& table, const ImportMap& map,
                       const std::filesystem::path& data_dir, ImportReport* report = nullptr,
                       const ImportOptions& options = {});
// A Vicon Nexus CSV export (datasets/nexus_csv.h) read from `path`: markers
// from Trajectories, plates from Devices, the analysed side's ankle angle
// and moment from Model Outputs when the map names them (see
// import_nexus.cpp).
Session ImportNexus(const NexusExport& file, const std::string& path, const ImportMap& map,
                    ImportReport* report = nullptr, const ImportOptions& options = {});
// Dispatches on map.format, else on the file extension (.c3d / .csv); a
// .csv whose first line is a Nexus block name (Trajectories, Model Outputs,
// Devices) is a Nexus export, any other .csv a CSV table.
Session ImportRecording(const std::filesystem::path& path, const ImportMap& map,
                        ImportReport* report = nullptr, const ImportOptions& options = {});

// The detected axes for a lab-frame marker set (see 2. above); `why` says
// which rule decided. Throws InputError when neither rule applies.
AxisMap DetectAxes(const MarkerSet& lab_markers, const std::map<std::string, std::string>& roles,
                   SignedAxis vertical, std::string* why);

}  // namespace ankletune::datasets
