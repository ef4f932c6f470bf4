// Reader for the CSV that Vicon Nexus exports: its Trajectories, Model
// Outputs and Devices blocks.
//
// Every block has the same five-line header, then frames up to a blank line
// (or the end of the file); blocks follow one another in any order:
//   Trajectories | Model Outputs | Devices     <- the block's name, alone
//   100                                  <- its sampling rate in Hz
//   ,,Subj:LASI,,,Subj:RASI,,,...        <- each name spans its columns (up
//                                           to the next name)
//   Frame,Sub Frame,X,Y,Z,X,Y,Z,...      <- one component per column
//   ,,mm,mm,mm,mm,mm,mm,...              <- one unit per column
//   1,0,231.5,-120.2,950.1,...           <- frames; empty cells for gaps
//
// Trajectories: names start X,Y,Z triplets in mm. The "Subject:" prefix is
// stripped; a stripped name that is a value of the session's marker map
// (role -> name) is renamed to its role, so the result is in the session's
// canonical names (write it with an identity map). time_s = (frame - 1) /
// rate, as Nexus numbers the first frame of a trial 1. Positions are
// converted mm -> m; gaps stay NaN (fill with gap_fill.h).
//
// Model Outputs (Plug-in Gait and other models: LAnkleAngles in deg,
// LAnkleMoment in N.mm/kg, LAnklePower in W/kg, ...): each output its
// components (X, Y, Z), the "Subject:" prefix stripped, values converted to
// SI by their unit row (deg -> rad, N.mm/kg -> N·m/kg, mm -> m; the units
// below), time_s = (frame - 1) / rate.
//
// Devices (force plates, EMG, at the analog rate): Nexus writes several rows
// per camera frame, numbered by "Sub Frame" 0 .. S - 1, S = device rate /
// camera rate. Sample k = (frame - 1) · S + sub frame, time_s = k / rate, an
// integer sample index (no rounding drift). A device column group named
// "<plate> - Force" (Fx, Fy, Fz, N), "<plate> - Moment" (Mx, My, Mz, N.mm or
// N.m) or "<plate> - CoP" (Cx, Cy, Cz, mm) belongs to force plate <plate>;
// its values stay as Nexus exports them (lab axes; Nexus' Force is the load
// on the plate, the reaction on the subject is its negative). Every other
// group (EMG "... - Voltage") is a generic channel. When the file also has
// Trajectories, S must agree with the two rates.
//
// Units accepted (unit row): mm, m; deg, rad; N, N/kg; N.mm, Nmm, N.m, Nm
// (and / kg); W, W/kg; V, mV; an empty unit (dimensionless).
//
// Errors (InputError, file:line:column): no block of the kind asked for, a
// rate that is not a positive number, a name row whose first name is not in
// column 3 or a trajectory name that does not start a triplet, a component
// row that is not Frame,Sub Frame,... (X,Y,Z for trajectories), a unit
// outside the list (mm required for trajectories), a non-numeric cell, a
// value beyond the last column, frame / sub frame numbers that are not
// integers or not increasing, a sub frame count that disagrees with the
// rates, no frames.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "datasets/session.h"

namespace ankletune::datasets {

struct NexusTrajectories {
  double rate_hz = 0.0;
  MarkerSet markers;
};

// One output of the Model Outputs block, one column per component.
struct NexusModelOutput {
  std::string name;                           // "LAnkleAngles" (prefix stripped)
  std::vector<std::string> components;        // "X", "Y", "Z"
  std::vector<std::string> units_si;          // "rad", "N·m/kg", ... per component
  std::vector<std::vector<double>> values;    // [component][frame], SI; NaN = gap
};

struct NexusModelOutputs {
  double rate_hz = 0.0;
  std::vector<double> time_s;
  std::vector<NexusModelOutput> outputs;
  const NexusModelOutput* Find(const std::string& name) const;  // nullptr if absent
};

// A force plate of the Devices block: whichever of Force / Moment / CoP the
// export has (the others empty), lab axes, as exported.
struct NexusForcePlate {
  std::string name;                 // "Imported AMTI OR6 Series Force Plate #1"
  std::vector<Vec3> force_n;        // Fx, Fy, Fz
  std::vector<Vec3> moment_nm;      // Mx, My, Mz
  std::vector<Vec3> cop_m;          // Cx, Cy, Cz
};

// Any other device column (EMG, a trigger, ...), SI.
struct NexusChannel {
  std::string device;               // the group name, "Delsys - Voltage"
  std::string component;            // the component row, "TA"
  std::string unit_si;
  std::vector<double> values;
};

struct NexusDevices {
  double rate_hz = 0.0;
  size_t sub_frames = 1;            // rows per camera frame (S)
  std::vector<double> time_s;       // k / rate, k = (frame - 1) · S + sub frame
  std::vector<NexusForcePlate> plates;
  std::vector<NexusChannel> channels;
};

// The blocks a Nexus export holds; each absent when the file lacks it.
struct NexusExport {
  std::optional<NexusTrajectories> trajectories;
  std::optional<NexusModelOutputs> model_outputs;
  std::optional<NexusDevices> devices;
};

// Every block (at least one of the three, else an InputError).
NexusExport ParseNexusCsv(std::string_view content, const std::string& name,
                          const std::map<std::string, std::string>& marker_map = {});
NexusExport ReadNexusCsv(const std::filesystem::path& path,
                         const std::map<std::string, std::string>& marker_map = {});

// Whether the file's first line is a block name (Trajectories, Model
// Outputs, Devices): how `ankletune import` tells a Nexus export from a flat
// CSV table with the same .csv extension.
bool IsNexusExport(const std::filesystem::path& path);

NexusTrajectories ReadNexusTrajectories(
    const std::filesystem::path& path,
    const std::map<std::string, std::string>& marker_map = {});
NexusTrajectories ParseNexusTrajectories(
    std::string_view content, const std::string& name,
    const std::map<std::string, std::string>& marker_map = {});

}  // namespace ankletune::datasets
