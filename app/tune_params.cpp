#include "app/tune_params.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <ctime>

#include "ankletune_version.h"
#include "datasets/content_hash.h"
#include "datasets/units.h"
#include "deploy/parameter_set.h"

namespace ankletune::app {

void WriteTunedParameters(const tuning::TuneJob& job, const nlohmann::json& result,
                          const std::filesystem::path& out_dir) {
  using datasets::units::NmPerDegToNmPerRad;
  using datasets::units::NmsPerDegToNmsPerRad;
  const auto& runs = result.at("runs");
  const std::string hash = "fnv1a64:" + datasets::HashFileFnv1a64(out_dir / "result.json");
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));

  tuning::ThrowIfEveryEvaluationFailed(result);  // the "optimum" is the start point
  tuning::ThrowIfTunedSetFell(result);  // such a set goes to no device
  for (size_t i = 0; i < runs.size(); ++i) {
    const auto& run = runs[i];
    std::vector<double> x;
    for (const auto& v : job.variables) x.push_back(run.at("optimum").at(v.name).get<double>());
    const tuning::ControllerSetting s = tuning::SettingFromVector(job, x);
    deploy::ParameterSet set;
    set.block.admittance.k_d_nm_per_rad = static_cast<float>(NmPerDegToNmPerRad(s.k_d_nm_per_deg));
    set.block.admittance.feedback_gain_k = static_cast<float>(s.feedback_gain_k);
    set.block.admittance.b_d_nms_per_rad = static_cast<float>(NmsPerDegToNmsPerRad(s.b_d_nms_per_deg));
    if (s.equilibrium_offset_deg != 0.0) {
      controllers::ShiftGaitReference(
          &set.block, static_cast<float>(datasets::units::DegToRad(s.equilibrium_offset_deg)));
    }
    controllers::SealParameterBlock(&set.block);
    std::string terrain;
    for (const auto& t : run.at("terrains")) terrain += (terrain.empty() ? "" : "+") + t.get<std::string>();
    set.provenance.subject = job.subject_id;
    set.provenance.terrain = terrain;
    set.provenance.created_utc = stamp;
    set.provenance.tool_version = ANKLETUNE_VERSION;
    set.provenance.sources.push_back({"tuning", (out_dir / "result.json").string(), hash});
    const std::string name = runs.size() == 1 || i == 0 ? "params.json" : "params_" + terrain + ".json";
    deploy::WriteParameterSet(out_dir / name, set, deploy::ParameterFormat::kJson);
    if (runs.size() > 1 && i == 0) {
      deploy::WriteParameterSet(out_dir / ("params_" + terrain + ".json"), set,
                                deploy::ParameterFormat::kJson);
    }
  }
}

}  // namespace ankletune::app
