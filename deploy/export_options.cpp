// Export-time changes to a parameter set (see export_options.h).
#include "deploy/export_options.h"

#include <ctime>

#include "datasets/content_hash.h"
#include "datasets/units.h"

namespace ankletune::deploy {
namespace u = ankletune::datasets::units;

void ApplyOverrides(ParameterSet* set, const ExportOverrides& o) {
  Provenance& p = set->provenance;
  if (o.subject) p.subject = *o.subject;
  if (o.terrain) p.terrain = *o.terrain;
  if (o.device_serial) p.device_serial = *o.device_serial;
  if (o.firmware_min) set->firmware_min = *o.firmware_min;
  if (o.firmware_max) set->firmware_max = *o.firmware_max;
  controllers::ParameterBlock& b = set->block;
  if (o.parameter_set_id) b.parameter_set_id = *o.parameter_set_id;
  if (o.generation) b.generation = *o.generation;
  if (o.k_d_nm_per_deg) {
    b.admittance.k_d_nm_per_rad = static_cast<float>(u::NmPerDegToNmPerRad(*o.k_d_nm_per_deg));
  }
  if (o.feedback_gain_k_mm_per_deg) {
    b.admittance.feedback_gain_k = static_cast<float>(*o.feedback_gain_k_mm_per_deg);
  }
  if (o.b_d_nms_per_deg) {
    b.admittance.b_d_nms_per_rad = static_cast<float>(u::NmsPerDegToNmsPerRad(*o.b_d_nms_per_deg));
  }
  controllers::SealParameterBlock(&b);
}

SourceRecord HashSource(const std::string& role, const std::filesystem::path& path) {
  return {role, path.string(), "fnv1a64:" + datasets::HashFileFnv1a64(path)};
}

std::string NowUtcIso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace ankletune::deploy
