// The C3D path of datasets/import.h: markers, axes, plates, events and
// subject from a C3D file.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "datasets/force_plate.h"
#include "datasets/import.h"
#include "datasets/import_detail.h"
#include "datasets/input_error.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

using namespace import_detail;

}  // namespace

Session ImportC3d(const c3d::File& file, const ImportMap& map, ImportReport* report_out,
                  const ImportOptions& options) {
  ImportReport local;
  ImportReport* report = report_out ? report_out : &local;
  *report = ImportReport{};
  Session s;
  const size_t n = file.frame_count;
  if (n < 2) throw InputError(file.path + ": " + std::to_string(n) + " frames, expected at least 2");

  // 1. markers for the roles, in lab coordinates first.
  MarkerSet lab;
  lab.time_s.resize(n);
  for (size_t i = 0; i < n; ++i) lab.time_s[i] = file.FrameTime(i);
  const RoleMap roles = FindRoles(
      map, [&](const std::string& nm) { return file.PointIndex(nm) >= 0; }, file.path,
      "POINT:LABELS", report);
  for (const char* role : kMarkerRoles) {
    const auto it = roles.find(role);
    if (it == roles.end()) continue;
    const std::string& name = it->second;
    if (lab.Find(name)) continue;  // one label serving two roles
    const size_t idx = static_cast<size_t>(file.PointIndex(name));
    MarkerTrajectory t;
    t.name = name;
    t.position_m.resize(n);
    for (size_t i = 0; i < n; ++i) t.position_m[i] = file.Point(i, idx);
    lab.markers.push_back(std::move(t));
  }

  // 2. axes.
  SignedAxis vertical{2, 1.0};
  if (const c3d::Parameter* ys = file.Find("POINT", "Y_SCREEN"); ys && !ys->strings.empty()) {
    vertical = ParseSignedAxis(ys->strings[0], file.path + ": parameter POINT:Y_SCREEN");
  }
  const AxisMap axes = SessionMarkers(lab, roles, map, vertical, &s, report);
  const bool treadmill = IsTreadmill(s.markers, roles);

  // 3-4. plates -> CoP per foot.
  s.cop.time_s = lab.time_s;
  ForcePlateOptions po;
  po.min_vertical_force_n = map.min_vertical_force_n;
  po.lab_up_axis = axes.vt.lab_axis;
  po.lab_up_sign = axes.vt.sign;
  const auto plates = ComputeForcePlates(file, po);
  std::vector<std::vector<Vec3>> cop(plates.size());
  std::vector<std::vector<double>> fz(plates.size());
  for (size_t p = 0; p < plates.size(); ++p) {
    if (plates[p].sign_flipped) {
      report->notes.push_back("plate " + std::to_string(p + 1) +
                              ": channels carry the force on the plate; negated to the reaction");
    }
    fz[p] = plates[p].vertical_force_n;
    cop[p].reserve(n);
    for (const auto& c : plates[p].cop_m) cop[p].push_back(Valid(c) ? ToSession(c, axes) : Vec3{});
  }
  if (plates.empty()) {
    report->notes.push_back("no FORCE_PLATFORM: cop.csv has no force data");
    s.cop.time_s.clear();
  } else {
    BuildCop(cop, fz, map.plate_feet, s.markers, roles, treadmill, s.cop.time_s, &s, report);
  }

  // 5. events.
  if (map.events == EventSource::kRecorded) {
    size_t ignored = 0;
    for (const auto& e : file.events) {
      const std::string label = Lower(e.label), ctx = Lower(e.context);
      GaitEvent g;
      g.time_s = e.time_s;
      if (ctx == "left") g.side = Side::kLeft;
      else if (ctx == "right") g.side = Side::kRight;
      else {
        ++ignored;
        continue;
      }
      if (label.find("strike") != std::string::npos || label.find("contact") != std::string::npos) {
        g.kind = EventKind::kFootStrike;
      } else if (label.find("off") != std::string::npos) {
        g.kind = EventKind::kToeOff;
      } else {
        ++ignored;
        continue;
      }
      s.recorded_events.push_back(g);
    }
    if (ignored > 0) {
      report->notes.push_back(std::to_string(ignored) + " C3D events other than Left/Right "
                              "Foot Strike/Foot Off were not kept");
    }
    if (file.events.empty()) report->notes.push_back("the C3D file has no EVENT group events");
    SortEvents(&s.recorded_events);
  } else if (map.events == EventSource::kCsv) {
    const auto dir = std::filesystem::path(file.path).parent_path();
    s.recorded_events = EventsFromCsv(dir / map.events_file, map);
  } else if (map.events == EventSource::kDetect) {
    report->notes.push_back("events: none recorded; detected at analysis (gait/events.h)");
  }
  report->events = s.recorded_events.size();

  // Subject from the file's PROCESSING group, then the map and the flags.
  FromRecording recorded;
  if (const c3d::Parameter* bm = file.Find("PROCESSING", "BODYMASS"); bm && !bm->numbers.empty() &&
                                                                     bm->numbers[0] > 10.0) {
    s.meta.subject.mass_kg = bm->numbers[0];
    recorded.mass = true;
  }
  {
    const c3d::Parameter* ll = file.Find("PROCESSING", "LLEGLENGTH");
    const c3d::Parameter* rl = file.Find("PROCESSING", "RLEGLENGTH");
    if (ll && rl && !ll->numbers.empty() && !rl->numbers.empty() && ll->numbers[0] > 300.0 &&
        rl->numbers[0] > 300.0) {
      s.meta.subject.leg_length_m = units::MmToM(0.5 * (ll->numbers[0] + rl->numbers[0]));
      recorded.leg_length = true;
    }
  }
  if (const c3d::Parameter* sn = file.Find("SUBJECTS", "NAMES"); sn && !sn->strings.empty() &&
                                                                !sn->strings[0].empty()) {
    s.meta.subject.id = sn->strings[0];
  }
  FinishMeta(&s, map, file.point_rate_hz, options, recorded, report);
  if (s.meta.notes.empty()) s.meta.notes = "imported from " + std::filesystem::path(file.path).filename().string();

  // 6. speed.
  FinishSpeed(&s, map, options, kNaN, roles, treadmill, report);
  CheckPlausible(s, file.path);
  return s;
}

}  // namespace ankletune::datasets
