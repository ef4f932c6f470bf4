// Reader for the trajectory CSV that Vicon Nexus exports.
//
// Layout (one block; other blocks such as "Devices" or "Model Outputs" may
// come before or after it, separated by a blank line):
//   Trajectories
//   100                                  <- frame rate in Hz
//   ,,Subj:LASI,,,Subj:RASI,,,...        <- each name spans its X,Y,Z columns
//   Frame,Sub Frame,X,Y,Z,X,Y,Z,...
//   ,,mm,mm,mm,mm,mm,mm,...
//   1,0,231.5,-120.2,950.1,...           <- frames; empty cells for gaps
//
// The "Subject:" prefix is stripped; a stripped name that is a value of the
// session's marker map (role -> name) is renamed to its role, so the result
// is in the session's canonical names (write it with an identity map).
// time_s = (frame - 1) / rate, as Nexus numbers the first frame of a trial 1.
// Positions are converted mm -> m; gaps stay NaN (fill with gap_fill.h).
//
// Errors (InputError, file:line:column): no "Trajectories" line, a rate that
// is not a positive number, a marker name row whose names do not start a
// triplet, an axis row that is not Frame,Sub Frame,X,Y,Z..., a unit other
// than mm, a non-numeric cell, non-increasing frame numbers, no frames.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "datasets/session.h"

namespace ankletune::datasets {

struct NexusTrajectories {
  double rate_hz = 0.0;
  MarkerSet markers;
};

NexusTrajectories ReadNexusTrajectories(
    const std::filesystem::path& path,
    const std::map<std::string, std::string>& marker_map = {});
NexusTrajectories ParseNexusTrajectories(
    std::string_view content, const std::string& name,
    const std::map<std::string, std::string>& marker_map = {});

}  // namespace ankletune::datasets
