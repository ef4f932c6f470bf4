// The Vicon Nexus CSV path of datasets/import.h: markers from the
// Trajectories block, force plates from the Devices block (datasets/
// nexus_csv.h), then the plate contacts, events, subject and speed of the
// C3D path.
//
// A Devices plate becomes one value per camera frame, as ComputeForcePlates
// does for a C3D file: the S sub-frame rows of frame f (device samples
// k = f·S .. f·S + S - 1) give the mean vertical reaction
//   Fz_f = (1/S) Σ_k Fz_k
// and the force-weighted CoP  c_f = Σ_k Fz_k c_k / Σ_k Fz_k  (the CoP of the
// mean wrench when the plate's surface is flat), NaN while Fz_f is below the
// map's plates.min_vertical_force_n. Nexus exports the load on the plate;
// the reaction on the subject is its negative (a plate whose vertical force
// is negative overall as exported already carries the reaction and is kept,
// with a note).
//
// The ankle of the analysed side (map [prosthesis.<side>] ankle_angle /
// ankle_moment = { output, component, sign }) comes from the Model Outputs
// block, in SI by the export's unit row (deg -> rad; N.mm -> N·m; a moment
// per kg, Plug-in Gait's N.mm/kg, times the subject's mass, which must then
// be given), then the CSV path's FillAnkle with the map's sign:
//   angle_rad = sign_a · value_rad,  moment_Nm = sign_m · value_Nm[/kg] · mass_kg
// Plug-in Gait's AnkleAngles X is dorsiflexion-positive and its AnkleMoment
// X (internal moment) plantarflexor-positive: sign = "dorsiflexion_positive"
// and "plantarflexion_positive" keep them as they are.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "datasets/import.h"
#include "datasets/import_detail.h"
#include "datasets/input_error.h"
#include "datasets/nexus_csv.h"

namespace ankletune::datasets {
namespace {

using namespace import_detail;

// "Pat01:LASI" -> "LASI": the reader strips the prefix from the file's names.
std::string StripSubject(const std::string& name) {
  const size_t colon = name.rfind(':');
  return colon == std::string::npos ? name : name.substr(colon + 1);
}

std::string Joined(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& x : v) out += (out.empty() ? "" : ", ") + x;
  return out;
}

// One ankle channel's Model Output component, the channel's factor set from
// its SI unit. Errors name the map key.
const std::vector<double>& ModelOutputValues(const NexusModelOutputs& mo, const std::string& path,
                                            const std::string& key, bool angle, double mass_kg,
                                            bool mass_given, ColumnChannel* c) {
  if (c->output.empty()) {
    throw InputError(key + ": column '" + c->column + "' names a CSV column; for the Nexus export " + path +
                     " give output = \"<Model Output>\" (and component)");
  }
  const NexusModelOutput* o = mo.Find(StripSubject(c->output));
  if (!o) {
    std::vector<std::string> names;
    for (const NexusModelOutput& x : mo.outputs) names.push_back(x.name);
    throw InputError(key + ".output: '" + c->output + "' is not in the Model Outputs block of " + path +
                     " (it has: " + Joined(names) + ")");
  }
  const auto it = std::find(o->components.begin(), o->components.end(), c->component);
  if (it == o->components.end()) {
    throw InputError(key + ".component: '" + c->component + "' is not a component of '" + o->name + "' in " +
                     path + " (it has: " + Joined(o->components) + ")");
  }
  const size_t j = static_cast<size_t>(it - o->components.begin());
  const std::string& unit = o->units_si[j];
  if (angle && unit == "rad") {
    c->to_si = 1.0;
  } else if (!angle && unit == "N·m") {
    c->to_si = 1.0;
  } else if (!angle && unit == "N·m/kg") {
    if (!mass_given) {
      throw InputError(key + ": '" + o->name + "' " + c->component + " in " + path +
                       " is per kg of body mass: give [subject] mass_kg in the map or --mass-kg");
    }
    c->to_si = mass_kg;
  } else {
    throw InputError(key + ": '" + o->name + "' " + c->component + " in " + path + " is in '" + unit +
                     "', expected " + (angle ? "an angle (deg or rad)" : "a moment (N.mm, N.m, or per kg)"));
  }
  return o->values[j];
}

}  // namespace

Session ImportNexus(const NexusExport& file, const std::string& path, const ImportMap& map,
                    ImportReport* report_out, const ImportOptions& options) {
  ImportReport local;
  ImportReport* report = report_out ? report_out : &local;
  *report = ImportReport{};
  if (!file.trajectories) throw InputError(path + ": no 'Trajectories' block (markers are required)");
  const NexusTrajectories& traj = *file.trajectories;
  const size_t n = traj.markers.time_s.size();
  if (n < 2) throw InputError(path + ": " + std::to_string(n) + " Trajectories frames, expected at least 2");
  Session s;

  // 1. markers for the roles, in lab coordinates first, under the names the
  // reader gives them (prefix stripped), the map's names stripped alike.
  ImportMap stripped = map;
  for (auto& [role, name] : stripped.marker_names) name = StripSubject(name);
  const RoleMap roles = FindRoles(
      stripped, [&](const std::string& nm) { return traj.markers.Find(nm) != nullptr; }, path,
      "the Trajectories block", report);
  MarkerSet lab;
  lab.time_s = traj.markers.time_s;
  for (const char* role : kMarkerRoles) {
    const auto it = roles.find(role);
    if (it == roles.end() || lab.Find(it->second)) continue;  // one marker serving two roles
    lab.markers.push_back(*traj.markers.Find(it->second));
  }

  // 2. axes (Nexus' lab frame has +z up).
  const AxisMap axes = SessionMarkers(lab, roles, map, SignedAxis{2, 1.0}, &s, report);
  const bool treadmill = IsTreadmill(s.markers, roles);

  // 3-4. Devices plates at the camera rate -> CoP per foot.
  s.cop.time_s = lab.time_s;
  std::vector<std::vector<Vec3>> cop;
  std::vector<std::vector<double>> fz;
  if (file.devices) {
    const NexusDevices& dev = *file.devices;
    const double first_frame = std::round(traj.markers.time_s[0] * traj.rate_hz);
    for (size_t p = 0; p < dev.plates.size(); ++p) {
      const NexusForcePlate& plate = dev.plates[p];
      if (plate.force_n.empty() || plate.cop_m.empty()) {
        report->notes.push_back("plate " + std::to_string(p + 1) + " (" + plate.name +
                                "): no Force or CoP columns, left out");
        continue;
      }
      const auto up = [&](const Vec3& f) { return axes.vt.sign * Component(f, axes.vt.lab_axis); };
      double exported_up = 0.0;
      for (const Vec3& f : plate.force_n) {
        if (!std::isnan(f.x + f.y + f.z)) exported_up += up(f);
      }
      const double sign = exported_up > 0.0 ? 1.0 : -1.0;  // to the reaction
      if (sign > 0.0) {
        report->notes.push_back("plate " + std::to_string(p + 1) +
                                ": Force carries the reaction on the subject; kept as exported");
      }
      std::vector<double> sum_f(n, 0.0), sum_w(n, 0.0);
      std::vector<Vec3> sum_c(n, Vec3{0.0, 0.0, 0.0});
      for (size_t k = 0; k < dev.time_s.size(); ++k) {
        const double sample = std::round(dev.time_s[k] * dev.rate_hz);
        const double frame = std::floor(sample / static_cast<double>(dev.sub_frames)) - first_frame;
        if (frame < 0.0 || frame >= static_cast<double>(n)) continue;
        const size_t i = static_cast<size_t>(frame);
        const double f = sign * up(plate.force_n[k]);
        if (std::isnan(f)) continue;
        sum_f[i] += f;
        const Vec3& c = plate.cop_m[k];
        if (f > 0.0 && Valid(c)) {
          sum_w[i] += f;
          sum_c[i] = Vec3{sum_c[i].x + f * c.x, sum_c[i].y + f * c.y, sum_c[i].z + f * c.z};
        }
      }
      fz.emplace_back(n, 0.0);
      cop.emplace_back(n);
      for (size_t i = 0; i < n; ++i) {
        fz.back()[i] = sum_f[i] / static_cast<double>(dev.sub_frames);
        if (fz.back()[i] >= map.min_vertical_force_n && sum_w[i] > 0.0) {
          const Vec3 c{sum_c[i].x / sum_w[i], sum_c[i].y / sum_w[i], sum_c[i].z / sum_w[i]};
          cop.back()[i] = ToSession(c, axes);
        }
      }
    }
  }
  if (cop.empty()) {
    report->notes.push_back("no force plate in a Devices block: cop.csv has no force data");
    s.cop.time_s.clear();
  } else {
    BuildCop(cop, fz, map.plate_feet, s.markers, roles, treadmill, s.cop.time_s, &s, report);
  }

  // 5. events: a Nexus CSV export carries none.
  if (map.events == EventSource::kRecorded) {
    report->notes.push_back("events: a Nexus CSV export carries none; detected at analysis "
                            "(gait/events.h), or give them with events.source = \"csv\"");
  } else if (map.events == EventSource::kCsv) {
    s.recorded_events = EventsFromCsv(std::filesystem::path(path).parent_path() / map.events_file, map);
  } else if (map.events == EventSource::kDetect) {
    report->notes.push_back("events: none recorded; detected at analysis (gait/events.h)");
  }
  report->events = s.recorded_events.size();

  // 6-8. subject (map and flags only), speed, plausibility.
  FinishMeta(&s, map, traj.rate_hz, options, FromRecording{}, report);
  Side side;
  if (const CsvAnkleColumns* a = AnkleChannels(s, map, options, &side, report)) {
    const std::string key = map.path + ": prosthesis." + ToString(side);
    if (!file.model_outputs) {
      throw InputError(key + ": " + path + " has no 'Model Outputs' block for the ankle angle and moment");
    }
    const NexusModelOutputs& mo = *file.model_outputs;
    const bool mass_given = map.mass_given || options.mass_kg.has_value();
    CsvAnkleColumns in_si = *a;
    const auto& angle = ModelOutputValues(mo, path, key + ".ankle_angle", true, s.meta.subject.mass_kg,
                                          mass_given, &in_si.angle);
    const auto& moment = ModelOutputValues(mo, path, key + ".ankle_moment", false, s.meta.subject.mass_kg,
                                           mass_given, &in_si.moment);
    // prosthesis.csv needs both values in every row: frames with a gap in
    // either (Plug-in Gait leaves the trial's ends empty) are left out and
    // counted; its time column keeps the others' times.
    std::vector<double> kept_t, kept_angle, kept_moment;
    for (size_t i = 0; i < mo.time_s.size(); ++i) {
      if (std::isnan(angle[i]) || std::isnan(moment[i])) continue;
      kept_t.push_back(mo.time_s[i]);
      kept_angle.push_back(angle[i]);
      kept_moment.push_back(moment[i]);
    }
    if (kept_t.size() < 2) {
      throw InputError(key + ": '" + a->angle.output + "' / '" + a->moment.output + "' in " + path + ": " +
                       std::to_string(kept_t.size()) + " frames with both values, expected at least 2");
    }
    if (kept_t.size() < mo.time_s.size()) {
      report->notes.push_back("ankle: " + std::to_string(mo.time_s.size() - kept_t.size()) + " of " +
                              std::to_string(mo.time_s.size()) +
                              " Model Outputs frames have a gap in the angle or moment: left out of prosthesis.csv");
    }
    FillAnkle(&s, side, kept_t, kept_angle, kept_moment, in_si, a->angle.output + " " + a->angle.component,
              a->moment.output + " " + a->moment.component, report);
    ReportTimeGaps(kept_t, path + " Model Outputs", report);
    s.meta.prosthesis_rate_hz = mo.rate_hz;
  }
  if (s.meta.notes.empty()) s.meta.notes = "imported from " + std::filesystem::path(path).filename().string();
  FinishSpeed(&s, map, options, kNaN, roles, treadmill, report);
  CheckPlausible(s, path);
  return s;
}

}  // namespace ankletune::datasets
