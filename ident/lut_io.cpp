// Writing and reading the LUT fit files (see lut_io.h).
#include "ident/lut_io.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

#include "ankletune_version.h"
#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "datasets/json_text.h"
#include "datasets/units.h"
#include "ident/fit_report_inversion.h"

namespace ankletune::ident {
namespace {

using controllers::AxisNode;
using controllers::LutAxis;
using datasets::InputError;
using nlohmann::json;
namespace units = datasets::units;

constexpr const char* kFormat = "ankletune-lut";
constexpr int kFormatVersion = 1;

// Unit of a quantity written to files, from SI.
enum class Quantity { kMotorPosition, kAngle, kMoment };
double ToFile(Quantity q, double si) {
  switch (q) {
    case Quantity::kMotorPosition:
      return units::MToMm(si);
    case Quantity::kAngle:
      return units::RadToDeg(si);
    case Quantity::kMoment:
      return si;
  }
  return si;
}
double FromFile(Quantity q, double v) {
  switch (q) {
    case Quantity::kMotorPosition:
      return units::MmToM(v);
    case Quantity::kAngle:
      return units::DegToRad(v);
    case Quantity::kMoment:
      return v;
  }
  return v;
}
const char* Name(Quantity q) {
  switch (q) {
    case Quantity::kMotorPosition:
      return "motor_position_mm";
    case Quantity::kAngle:
      return "ankle_angle_deg";
    case Quantity::kMoment:
      return "moment_nm";
  }
  return "?";
}

double F(float v) { return static_cast<double>(v); }

json AxisJson(const LutAxis& a, Quantity q) {
  return {{"quantity", Name(q)},
          {"min", ToFile(q, F(a.min))},
          {"step", ToFile(q, F(a.step))},
          {"count", a.count}};
}

json Provenance(const LutFitResult& r) {
  json inputs = json::array();
  for (const auto& in : r.inputs)
    inputs.push_back({{"path", in.path}, {"fnv1a64", in.fnv1a64}, {"rows", in.rows}});
  return inputs;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// The LUT3 round-trip grid (ident/fit_report_inversion.h) in file units;
// points outside the fitted motor range are null.
json InversionErrorJson(const InversionErrorGrid& g) {
  auto values = [](const std::vector<double>& v, double scale) {
    json a = json::array();
    for (double x : v) a.push_back(std::isfinite(x) ? json(x * scale) : json(nullptr));
    return a;
  };
  json in_range = json::array();
  for (uint8_t b : g.in_range) in_range.push_back(b != 0);
  const double mm_per_m = units::MToMm(1.0);
  return {{"description",
           "LUT3 round trip on LUT3's nodes and midpoints: recovered = LUT3(q, M) (cubic, as on the "
           "device), true = root of S(x, q) = M; position_err = recovered - true, moment_err = "
           "S(recovered, q) - M; null where the true root is outside the motor range"},
          {"layout", "values[i_angle * moment_nm.count + i_moment]"},
          {"interpolation", "cubic"},
          {"ankle_angle_deg",
           {{"quantity", "ankle_angle_deg"},
            {"min", units::RadToDeg(g.angle_min_rad)},
            {"step", units::RadToDeg(g.angle_step_rad)},
            {"count", g.n_angle}}},
          {"moment_nm",
           {{"quantity", "moment_nm"}, {"min", g.moment_min_nm}, {"step", g.moment_step_nm}, {"count", g.n_moment}}},
          {"recovered_motor_position_mm", values(g.recovered_motor_position_m, mm_per_m)},
          {"true_motor_position_mm", values(g.true_motor_position_m, mm_per_m)},
          {"position_err_mm", values(g.position_err_m, mm_per_m)},
          {"moment_err_nm", values(g.moment_err_nm, 1.0)},
          {"in_range", in_range},
          {"n_in_range", g.n_in_range},
          {"max_abs_position_err_mm", g.max_abs_position_err_m * mm_per_m},
          {"max_abs_moment_err_nm", g.max_abs_moment_err_nm}};
}

}  // namespace

std::string FormatLutJson(const LutFitResult& r) {
  const size_t n1 = static_cast<size_t>(r.lut1.x.count) * r.lut1.y.count;
  const size_t n3 = static_cast<size_t>(r.lut3.x.count) * r.lut3.y.count;
  json j;
  j["format"] = kFormat;
  j["format_version"] = kFormatVersion;
  j["tool_version"] = ANKLETUNE_VERSION;
  j["inputs"] = Provenance(r);
  j["units"] = {{"motor_position", "mm"}, {"ankle_angle", "deg"}, {"moment", "N·m"}};
  j["layout"] = "values[ix * y.count + iy]";
  json lut1 = {{"description", "LUT1: moment_nm = f(motor_position_mm, ankle_angle_deg)"},
               {"x", AxisJson(r.lut1.x, Quantity::kMotorPosition)},
               {"y", AxisJson(r.lut1.y, Quantity::kAngle)}};
  json m = json::array(), se = json::array(), cov = json::array();
  for (size_t k = 0; k < n1; ++k) {
    m.push_back(F(r.lut1.values[k]));
    se.push_back(F(r.lut1_std_err_nm.at(k)));
    cov.push_back(r.lut1_covered.at(k) != 0);
  }
  lut1["moment_nm"] = m;
  lut1["std_err_nm"] = se;
  lut1["covered"] = cov;
  j["lut1"] = lut1;
  json lut2 = {{"description", "LUT2: unloaded ankle_angle_deg = f(motor_position_mm) at M = 0"},
               {"x", AxisJson(r.lut2.x, Quantity::kMotorPosition)}};
  json a = json::array(), ex2 = json::array();
  for (int i = 0; i < r.lut2.x.count; ++i) {
    a.push_back(ToFile(Quantity::kAngle, F(r.lut2.values[i])));
    ex2.push_back(r.lut2_extrapolated.at(i) != 0);
  }
  lut2["ankle_angle_deg"] = a;
  lut2["extrapolated"] = ex2;
  j["lut2"] = lut2;
  json lut3 = {{"description", "LUT3: motor_position_mm = f(ankle_angle_deg, moment_nm)"},
               {"x", AxisJson(r.lut3.x, Quantity::kAngle)},
               {"y", AxisJson(r.lut3.y, Quantity::kMoment)}};
  json x = json::array(), ex3 = json::array();
  for (size_t k = 0; k < n3; ++k) {
    x.push_back(ToFile(Quantity::kMotorPosition, F(r.lut3.values[k])));
    ex3.push_back(r.lut3_extrapolated.at(k) != 0);
  }
  lut3["motor_position_mm"] = x;
  lut3["extrapolated"] = ex3;
  j["lut3"] = lut3;
  return j.dump(1) + "\n";
}

std::string FormatFitReportJson(const LutFitResult& r) {
  const LutFitReport& p = r.report;
  json j;
  j["tool_version"] = ANKLETUNE_VERSION;
  j["inputs"] = Provenance(r);
  j["units"] = {{"min_dM_dx", "N·m/mm"}, {"moments", "N·m"}};
  j["n_samples"] = p.n_samples;
  j["n_nan_rows"] = p.n_nan_rows;
  j["n_outliers"] = p.n_outliers;
  j["rms_nm"] = p.rms_nm;
  j["mae_nm"] = p.mae_nm;
  j["cv_rms_nm"] = p.cv_rms_nm;
  j["smoothness_weight"] = p.smoothness_weight;
  json curve = json::array();
  for (const auto& c : p.cv_curve)
    curve.push_back({{"smoothness_weight", c.smoothness_weight}, {"cv_rms_nm", c.cv_rms_nm}});
  j["cv_curve"] = curve;
  j["robust_loss"] = p.robust_loss;
  j["robust_scale_nm"] = p.robust_scale_nm;
  j["min_dM_dx"] = p.min_dM_dx_nm_per_m * 1e-3;
  j["has_branches"] = p.has_branches;
  j["n_loading"] = p.n_loading;
  j["n_unloading"] = p.n_unloading;
  j["hysteresis_gap_nm"] = p.hysteresis_gap_nm;
  j["hysteresis_gap_max_nm"] = p.hysteresis_gap_max_nm;
  j["inversion_max_err_nm"] = p.inversion_max_err_nm;
  j["lut3_node_max_err_nm"] = p.lut3_node_max_err_nm;
  j["lut2_max_err_nm"] = p.lut2_max_err_nm;
  j["inversion_error"] = InversionErrorJson(EvaluateInversionError(r));
  j["n_covered_nodes"] = p.n_covered_nodes;
  j["n_lut1_nodes"] = static_cast<int>(r.lut1.x.count) * r.lut1.y.count;
  j["grid"] = {r.lut1.x.count, r.lut1.y.count};
  j["domain"] = {
      {"motor_position_mm",
       {ToFile(Quantity::kMotorPosition, F(r.lut1.x.min)),
        ToFile(Quantity::kMotorPosition, F(controllers::AxisMax(r.lut1.x)))}},
      {"ankle_angle_deg",
       {ToFile(Quantity::kAngle, F(r.lut1.y.min)), ToFile(Quantity::kAngle, F(controllers::AxisMax(r.lut1.y)))}}};
  j["ceres_iterations"] = p.ceres_iterations;
  j["fit_time_s"] = p.fit_time_s;
  j["ceres_report"] = p.ceres_report;
  return j.dump(1) + "\n";
}

std::string FormatLut1Csv(const LutFitResult& r) {
  std::string out = "motor_position_mm,ankle_angle_deg,moment_nm,std_err_nm,covered\n";
  for (int i = 0; i < r.lut1.x.count; ++i) {
    for (int j = 0; j < r.lut1.y.count; ++j) {
      const size_t k = static_cast<size_t>(i) * r.lut1.y.count + j;
      out += Number(ToFile(Quantity::kMotorPosition, F(AxisNode(r.lut1.x, i)))) + "," +
             Number(ToFile(Quantity::kAngle, F(AxisNode(r.lut1.y, j)))) + "," +
             Number(F(r.lut1.values[k])) + "," + Number(F(r.lut1_std_err_nm.at(k))) + "," +
             (r.lut1_covered.at(k) ? "1" : "0") + "\n";
    }
  }
  return out;
}

std::string FormatLut2Csv(const LutFitResult& r) {
  std::string out = "motor_position_mm,ankle_angle_deg\n";
  for (int i = 0; i < r.lut2.x.count; ++i)
    out += Number(ToFile(Quantity::kMotorPosition, F(AxisNode(r.lut2.x, i)))) + "," +
           Number(ToFile(Quantity::kAngle, F(r.lut2.values[i]))) + "\n";
  return out;
}

std::string FormatLut3Csv(const LutFitResult& r) {
  std::string out = "ankle_angle_deg,moment_nm,motor_position_mm\n";
  for (int i = 0; i < r.lut3.x.count; ++i) {
    for (int j = 0; j < r.lut3.y.count; ++j) {
      const size_t k = static_cast<size_t>(i) * r.lut3.y.count + j;
      out += Number(ToFile(Quantity::kAngle, F(AxisNode(r.lut3.x, i)))) + "," +
             Number(F(AxisNode(r.lut3.y, j))) + "," +
             Number(ToFile(Quantity::kMotorPosition, F(r.lut3.values[k]))) + "\n";
    }
  }
  return out;
}

void WriteLutOutputs(const std::filesystem::path& dir, const LutFitResult& result) {
  // Format everything first: a formatting failure must not leave a directory.
  const std::string lut_json = FormatLutJson(result);
  const std::string report_json = FormatFitReportJson(result);
  const std::string lut1 = FormatLut1Csv(result);
  const std::string lut2 = FormatLut2Csv(result);
  const std::string lut3 = FormatLut3Csv(result);
  datasets::AtomicDirectory out(dir);
  datasets::WriteFileAtomic(out.staging() / "lut.json", lut_json);
  datasets::WriteFileAtomic(out.staging() / "lut1.csv", lut1);
  datasets::WriteFileAtomic(out.staging() / "lut2.csv", lut2);
  datasets::WriteFileAtomic(out.staging() / "lut3.csv", lut3);
  datasets::WriteFileAtomic(out.staging() / "fit_report.json", report_json);
  out.Commit();
}

namespace {

struct Reader {
  std::string path;
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw InputError(path + ": field '" + field + "': " + what);
  }
  const json& Get(const json& obj, const std::string& key, const std::string& where) const {
    if (!obj.is_object() || !obj.contains(key)) Fail(where + key, "missing");
    return obj.at(key);
  }
  double Number(const json& obj, const std::string& key, const std::string& where) const {
    const json& v = Get(obj, key, where);
    if (!v.is_number()) Fail(where + key, "expected a number, got " + v.dump());
    const double d = v.get<double>();
    if (!std::isfinite(d)) Fail(where + key, "not finite");
    return d;
  }
  LutAxis Axis(const json& obj, const std::string& key, Quantity q, const std::string& where) const {
    const json& a = Get(obj, key, where);
    const std::string w = where + key + ".";
    const json& name = Get(a, "quantity", w);
    if (!name.is_string() || name.get<std::string>() != Name(q))
      Fail(w + "quantity", std::string("expected '") + Name(q) + "', got " + name.dump());
    LutAxis axis{};
    axis.min = static_cast<float>(FromFile(q, Number(a, "min", w)));
    axis.step = static_cast<float>(FromFile(q, Number(a, "step", w)));
    const double count = Number(a, "count", w);
    if (count < 2 || count > controllers::kLutMaxNodes || count != std::floor(count))
      Fail(w + "count", "expected an integer in 2.." + std::to_string(controllers::kLutMaxNodes) +
                            ", got " + std::to_string(count));
    axis.count = static_cast<uint16_t>(count);
    axis.reserved = 0;
    if (!(axis.step > 0.0f)) Fail(w + "step", "expected > 0");
    return axis;
  }
  void Values(const json& obj, const std::string& key, size_t count, Quantity q,
              const std::string& where, float* out) const {
    const json& v = Get(obj, key, where);
    if (!v.is_array() || v.size() != count)
      Fail(where + key, "expected an array of " + std::to_string(count) + " numbers");
    for (size_t i = 0; i < count; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
        Fail(where + key + "[" + std::to_string(i) + "]", "expected a finite number, got " + v[i].dump());
      out[i] = static_cast<float>(FromFile(q, v[i].get<double>()));
    }
  }
};

}  // namespace

LutTables LoadLutJson(const std::filesystem::path& path) {
  const std::string text = datasets::ReadFile(path);
  Reader rd{path.string()};
  const json j = datasets::ParseJsonText(text, path.string());
  const json& format = rd.Get(j, "format", "");
  if (!format.is_string() || format.get<std::string>() != kFormat)
    rd.Fail("format", std::string("expected '") + kFormat + "', got " + format.dump());
  if (rd.Number(j, "format_version", "") != kFormatVersion)
    rd.Fail("format_version", "expected " + std::to_string(kFormatVersion));
  LutTables t;
  const json& l1 = rd.Get(j, "lut1", "");
  t.lut1.x = rd.Axis(l1, "x", Quantity::kMotorPosition, "lut1.");
  t.lut1.y = rd.Axis(l1, "y", Quantity::kAngle, "lut1.");
  rd.Values(l1, "moment_nm", static_cast<size_t>(t.lut1.x.count) * t.lut1.y.count, Quantity::kMoment,
            "lut1.", t.lut1.values);
  const json& l2 = rd.Get(j, "lut2", "");
  t.lut2.x = rd.Axis(l2, "x", Quantity::kMotorPosition, "lut2.");
  rd.Values(l2, "ankle_angle_deg", t.lut2.x.count, Quantity::kAngle, "lut2.", t.lut2.values);
  const json& l3 = rd.Get(j, "lut3", "");
  t.lut3.x = rd.Axis(l3, "x", Quantity::kAngle, "lut3.");
  t.lut3.y = rd.Axis(l3, "y", Quantity::kMoment, "lut3.");
  rd.Values(l3, "motor_position_mm", static_cast<size_t>(t.lut3.x.count) * t.lut3.y.count,
            Quantity::kMotorPosition, "lut3.", t.lut3.values);
  return t;
}

}  // namespace ankletune::ident
