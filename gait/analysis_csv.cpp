#include "gait/analysis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ankletune_version.h"
#include "datasets/input_error.h"
#include "datasets/units.h"
#include "gait/com.h"
#include "gait/lyapunov.h"
#include "gait/mos.h"
#include "gait/signal.h"
#include "gait/stability.h"
#include "gait/statistics.h"
#include "gait/analysis_json.h"

namespace ankletune::gait {

using analysis_json::Num;
using analysis_json::Nums;
using analysis_json::SideName;
using datasets::InputError;
using datasets::units::kDegPerRad;
using nlohmann::json;

namespace {


std::string Csv(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (size_t i = 0; i < header.size(); ++i) out += (i ? "," : "") + header[i];
  out += "\n";
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i) out += (i ? "," : "") + r[i];
    out += "\n";
  }
  return out;
}

std::string Cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v.get<double>());
    return buf;
  }
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return v.dump();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> AnalysisCsvs(const json& an) {
  std::vector<std::pair<std::string, std::string>> files;
  {
    std::vector<std::vector<std::string>> rows;
    for (const json& s : an.at("strides").at("kept"))
      rows.push_back({Cell(s["side"]), Cell(s["start_s"]), Cell(s["end_s"]),
                      Cell(s["duration_s"]), Cell(s["toe_off_s"]), "1", ""});
    for (const json& s : an.at("strides").at("excluded"))
      rows.push_back({Cell(s["side"]), Cell(s["start_s"]), Cell(s["end_s"]),
                      Cell(s["duration_s"]), Cell(s["toe_off_s"]), "0", Cell(s["reason"])});
    std::sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) {
      return std::make_pair(x[0], std::stod(x[1])) < std::make_pair(y[0], std::stod(y[1]));
    });
    files.emplace_back("strides.csv", Csv({"side", "start_s", "end_s", "duration_s", "toe_off_s",
                                           "kept", "reason"}, rows));
  }
  {
    std::vector<std::vector<std::string>> rows;
    const json& fs = an.at("events").at("foot_strikes");
    const json& to = an.at("events").at("toe_offs");
    for (const char* side : {"left", "right"}) {
      for (const json& t : fs.at(side)) rows.push_back({Cell(t), side, "foot_strike"});
      for (const json& t : to.at(side)) rows.push_back({Cell(t), side, "toe_off"});
    }
    std::sort(rows.begin(), rows.end(),
              [](const auto& x, const auto& y) { return std::stod(x[0]) < std::stod(y[0]); });
    files.emplace_back("events.csv", Csv({"time_s", "side", "kind"}, rows));
  }
  if (an.contains("mean_curves")) {
    const json& mc = an["mean_curves"];
    std::vector<std::vector<std::string>> rows;
    for (size_t i = 0; i < mc["cycle_pct"].size(); ++i) {
      rows.push_back({Cell(mc["cycle_pct"][i]), Cell(mc["ankle_angle_deg"]["mean"][i]),
                      Cell(mc["ankle_angle_deg"]["sd"][i]), Cell(mc["ankle_moment_nm"]["mean"][i]),
                      Cell(mc["ankle_moment_nm"]["sd"][i]),
                      Cell(mc["ankle_velocity_deg_per_s"]["mean"][i]),
                      Cell(mc["ankle_velocity_deg_per_s"]["sd"][i])});
    }
    files.emplace_back("mean_curves.csv",
                       Csv({"cycle_pct", "angle_mean_deg", "angle_sd_deg", "moment_mean_nm",
                            "moment_sd_nm", "velocity_mean_deg_per_s", "velocity_sd_deg_per_s"},
                           rows));
  }
  if (an.contains("phase_portrait")) {
    const json& pp = an["phase_portrait"];
    std::vector<std::vector<std::string>> rows;
    for (size_t i = 0; i < pp["cycle_pct"].size(); ++i) {
      rows.push_back({Cell(pp["cycle_pct"][i]), Cell(pp["mean"]["angle_deg"][i]),
                      Cell(pp["mean"]["velocity_deg_per_s"][i]),
                      Cell(pp["variability"]["angle_sd_deg"][i]),
                      Cell(pp["variability"]["velocity_sd_deg_per_s"][i]),
                      Cell(pp["variability"]["normalised"][i])});
    }
    files.emplace_back("phase_portrait.csv",
                       Csv({"cycle_pct", "angle_mean_deg", "velocity_mean_deg_per_s",
                            "angle_sd_deg", "velocity_sd_deg_per_s", "normalised_variability"},
                           rows));
  }
  if (an.contains("steps") && an["steps"].contains("contacts")) {
    std::vector<std::vector<std::string>> rows;
    for (const json& c : an["steps"]["contacts"]) {
      const auto at = [&](const char* key, size_t i) {
        return c.contains(key) ? Cell(c[key][i]) : std::string();
      };
      rows.push_back({Cell(c["side"]), Cell(c["strike_s"]), Cell(c["toe_off_s"]),
                      Cell(c["cop_coverage"]), c.contains("mos_ml_mm") ? Cell(c["mos_ml_mm"]) : "",
                      c.contains("mos_ap_mm") ? Cell(c["mos_ap_mm"]) : "",
                      c.contains("mos_ml_signed_mm") ? Cell(c["mos_ml_signed_mm"]) : "",
                      at("com_mm", 0), at("com_mm", 1), at("xcom_mm", 0), at("xcom_mm", 1),
                      at("cop_mm", 0), at("cop_mm", 1),
                      c.contains("skipped") ? Cell(c["skipped"]) : ""});
    }
    files.emplace_back("steps.csv",
                       Csv({"side", "strike_s", "toe_off_s", "cop_coverage", "mos_ml_mm",
                            "mos_ap_mm", "mos_ml_signed_mm", "com_ml_mm", "com_ap_mm",
                            "xcom_ml_mm", "xcom_ap_mm", "cop_ml_mm", "cop_ap_mm", "skipped"},
                           rows));
  }
  const json& qs = an.at("quasi_stiffness");
  if (qs.contains("curve")) {
    std::vector<std::vector<std::string>> rows;
    for (const json& r : qs["curve"]) {
      rows.push_back({Cell(r["stance_pct"]), Cell(r["value"]), Cell(r["ci_low"]),
                      Cell(r["ci_high"])});
    }
    files.emplace_back("quasi_stiffness.csv",
                       Csv({"stance_pct", "quasi_stiffness_nm_per_deg", "ci_low_nm_per_deg",
                            "ci_high_nm_per_deg"},
                           rows));
  }
  return files;
}

}  // namespace ankletune::gait
