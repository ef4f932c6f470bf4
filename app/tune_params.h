// Writes the tuned parameter set of a `tune` run as DIR/params.json in the
// deploy format (deploy/parameter_set.h), one per terrain when the runs
// differ (DIR/params_<terrain>.json), validated by the device's validator.
#pragma once

#include <filesystem>

#include <nlohmann/json_fwd.hpp>

#include "tuning/tune_job.h"

namespace ankletune::app {

void WriteTunedParameters(const tuning::TuneJob& job, const nlohmann::json& result,
                          const std::filesystem::path& out_dir);

}  // namespace ankletune::app
