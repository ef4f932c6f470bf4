// The CSV path of datasets/import.h: one table of marker, CoP/force, ankle
// and belt-speed columns named by the map.
#include <array>
#include <cmath>
#include <sstream>

#include "datasets/import.h"
#include "datasets/import_detail.h"
#include "datasets/input_error.h"

namespace ankletune::datasets {

using namespace import_detail;

Session ImportCsvTable(const CsvTable& t, const ImportMap& map, const std::filesystem::path& data_dir,
                       ImportReport* report_out, const ImportOptions& options) {
  ImportReport local;
  ImportReport* report = report_out ? report_out : &local;
  *report = ImportReport{};
  Session s;
  const size_t n = t.rows();
  if (n < 2) throw InputError(t.path + ": " + std::to_string(n) + " rows, expected at least 2");
  std::vector<double> time = t.Column(map.time_column);
  for (size_t i = 0; i < n; ++i) {
    time[i] *= map.time_to_s;
    if (std::isnan(time[i]) || (i > 0 && !(time[i] > time[i - 1]))) {
      throw InputError(t.Where(i) + ": column '" + map.time_column +
                       "': time must be present and increasing");
    }
  }
  std::vector<double> dt(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) dt[i] = time[i + 1] - time[i];
  const double rate = 1.0 / Median(dt);

  // Markers in lab coordinates.
  MarkerSet lab;
  lab.time_s = time;
  std::map<std::string, std::string> roles;
  for (const auto& [role, c] : map.csv_markers) {
    roles[role] = c.name;
    if (lab.Find(c.name)) continue;
    MarkerTrajectory tr;
    tr.name = c.name;
    const auto& x = t.Column(c.lab_xyz[0]);
    const auto& y = t.Column(c.lab_xyz[1]);
    const auto& z = t.Column(c.lab_xyz[2]);
    tr.position_m.resize(n);
    for (size_t i = 0; i < n; ++i) tr.position_m[i] = Vec3{x[i] * c.to_m, y[i] * c.to_m, z[i] * c.to_m};
    lab.markers.push_back(std::move(tr));
  }
  for (const char* role : kMarkerRoles) {
    if (!roles.count(role)) report->missing_roles.push_back(role);
  }
  report->markers = roles;
  const AxisMap axes = SessionMarkers(lab, roles, map, SignedAxis{2, 1.0}, &s, report);

  // CoP per foot.
  FootCop* feet[2] = {&s.cop.left, &s.cop.right};
  bool any_cop = false;
  for (int f = 0; f < 2; ++f) {
    const CsvCopColumns& c = map.cop[f];
    if (!c.present()) continue;
    any_cop = true;
    // An axis without a column reads 0 (a force mat's vertical CoP axis).
    const std::vector<double> zeros(n, 0.0);
    std::array<const std::vector<double>*, 3> pos, force;
    for (size_t k = 0; k < 3; ++k) {
      pos[k] = c.lab_xyz[k].empty() ? &zeros : &t.Column(c.lab_xyz[k]);
      force[k] = c.force_vertical.empty() ? &t.Column(c.force_lab_xyz[k]) : &zeros;
    }
    const std::vector<double>* vertical = c.force_vertical.empty() ? nullptr : &t.Column(c.force_vertical);
    feet[f]->cop_ml_m.resize(n);
    feet[f]->cop_ap_m.resize(n);
    feet[f]->force_vt_n.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Vec3 p = ToSession(Vec3{(*pos[0])[i] * c.to_m, (*pos[1])[i] * c.to_m, (*pos[2])[i] * c.to_m}, axes);
      const Vec3 fv = ToSession(Vec3{(*force[0])[i], (*force[1])[i], (*force[2])[i]}, axes);
      feet[f]->force_vt_n[i] = vertical ? (*vertical)[i] : fv.z;
      const bool loaded = feet[f]->force_vt_n[i] >= map.min_vertical_force_n;
      feet[f]->cop_ml_m[i] = loaded ? p.x : kNaN;
      feet[f]->cop_ap_m[i] = loaded ? p.y : kNaN;
    }
  }
  if (any_cop && map.max_cop_to_foot_m) {
    // A foot's CoP lies under that foot; farther samples are combined or
    // corrupt CoPs of the other belt or both feet.
    const char* heels[2] = {"LHEE", "RHEE"};
    const char* toes[2] = {"LTOE", "RTOE"};
    for (int f = 0; f < 2; ++f) {
      if (!map.cop[f].present()) continue;
      const MarkerTrajectory* heel = RoleMarker(s.markers, roles, heels[f]);
      const MarkerTrajectory* toe = RoleMarker(s.markers, roles, toes[f]);
      if (!heel) {
        report->notes.push_back(std::string("cop.max_distance_to_foot_m: no ") + heels[f] +
                                " marker, " + (f == 0 ? "left" : "right") + " CoP kept unchecked");
        continue;
      }
      size_t dropped = 0, loaded = 0;
      for (size_t i = 0; i < n; ++i) {
        if (std::isnan(feet[f]->cop_ml_m[i])) continue;
        ++loaded;
        const double d = DistanceToSegment(feet[f]->cop_ml_m[i], feet[f]->cop_ap_m[i],
                                           heel->position_m[i], toe ? toe->position_m[i] : Vec3{});
        if (!(d <= *map.max_cop_to_foot_m)) {
          feet[f]->cop_ml_m[i] = feet[f]->cop_ap_m[i] = kNaN;
          ++dropped;
        }
      }
      std::ostringstream msg;
      msg << (f == 0 ? "left" : "right") << " CoP: " << dropped << " of " << loaded
          << " loaded samples farther than " << *map.max_cop_to_foot_m
          << " m from the foot markers dropped (NaN)";
      report->notes.push_back(msg.str());
    }
  }
  if (any_cop) {
    s.cop.time_s = time;
    for (FootCop* f : feet) {
      if (f->force_vt_n.empty()) {
        f->cop_ml_m.assign(n, kNaN);
        f->cop_ap_m.assign(n, kNaN);
        f->force_vt_n.assign(n, kNaN);
      }
    }
  } else {
    report->notes.push_back("no [cop] columns in the map: cop.csv has no force data");
  }

  // Ankle channels of one side -> prosthesis log.
  FinishMeta(&s, map, rate, options, FromRecording{}, report);
  Side side;
  if (const CsvAnkleColumns* a = AnkleChannels(s, map, options, &side, report)) {
    for (const ColumnChannel* c : {&a->angle, &a->moment}) {
      if (!c->present()) {
        throw InputError(map.path + ": prosthesis." + ToString(side) + "." +
                         (c == &a->angle ? "ankle_angle" : "ankle_moment") + ": output '" + c->output +
                         "' names a Nexus Model Output, but " + t.path +
                         " is a CSV table: give column = \"...\" and unit");
      }
    }
    FillAnkle(&s, side, time, t.Column(a->angle.column), t.Column(a->moment.column), *a, a->angle.column,
              a->moment.column, report);
  }

  // Events.
  if (map.events == EventSource::kCsv) {
    s.recorded_events = EventsFromCsv(data_dir / map.events_file, map);
  } else if (map.events == EventSource::kDetect || map.events == EventSource::kRecorded) {
    report->notes.push_back("events: none in a CSV table; detected at analysis (gait/events.h)");
  }
  report->events = s.recorded_events.size();

  // Speed.
  double belt_speed = kNaN;
  if (!map.speed_columns.empty()) {
    std::vector<double> all;
    for (const auto& c : map.speed_columns) {
      const auto& v = t.Column(c);
      all.insert(all.end(), v.begin(), v.end());
    }
    belt_speed = Median(all);
  }
  FinishSpeed(&s, map, options, belt_speed, roles, IsTreadmill(s.markers, roles), report);
  if (s.meta.notes.empty()) s.meta.notes = "imported from " + std::filesystem::path(t.path).filename().string();
  ReportTimeGaps(time, t.path + " column '" + map.time_column + "'", report);
  CheckPlausible(s, t.path);
  return s;
}

}  // namespace ankletune::datasets
