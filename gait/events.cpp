// Gait event detection from force mat, markers (Zeni et al. 2008) and the
// prosthesis log (see events.h).
#include "gait/events.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "datasets/input_error.h"
#include "gait/pipeline.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;
using datasets::Side;

const char* SideName(int side) { return side == 0 ? "left" : "right"; }
const char* Prefix(int side) { return side == 0 ? "L" : "R"; }

// The foot of the load ramp next to the loaded sample i, walking in `step`
// (-1 back, +1 forward) while the load stays positive and keeps falling.
size_t RampFoot(const std::vector<double>& load, size_t i, int step) {
  size_t k = i;
  while (true) {
    if (step < 0 && k == 0) break;
    if (step > 0 && k + 1 >= load.size()) break;
    const size_t next = step < 0 ? k - 1 : k + 1;
    if (!std::isfinite(load[next]) || !(load[next] < load[k])) break;
    k = next;
    if (load[k] <= 0.0) break;
  }
  return k;
}

// Contact onsets/offsets of a non-negative load signal (force, moment) by a
// threshold with hysteresis. Each onset is extrapolated back along the slope
// of the first two loaded samples to where the load left zero, and kept
// between the samples that bracket that zero crossing: the ramp's foot (the
// last sample at or below zero, or where the load stops falling going back)
// and the first loaded sample. A sample below the threshold may already carry
// load (0, 25.5, 76.1 N at 65 Hz: the onset lies half a step before the
// 25.5 N sample). Offsets symmetrically, forward. Contacts and gaps shorter
// than min_phase_s are dropped / merged. A NaN sample is unknown load: no
// onset is taken right after it (the load may have risen inside it), and a
// contact it interrupts has no offset.
void LoadEvents(const std::vector<double>& t, const std::vector<double>& load, double on,
                double off, double min_phase_s, std::vector<double>* onsets,
                std::vector<double>* offsets) {
  const size_t n = t.size();
  struct Contact {
    double on_s, off_s;
  };
  std::vector<Contact> contacts;
  bool loaded = false;
  bool armed = false;  // a contact in progress when the record starts has no onset
  double on_s = std::nan("");
  for (size_t i = 0; i < n; ++i) {
    const double f = load[i];
    if (!std::isfinite(f)) {
      // Unknown load (a frame the import could not give to one foot): an
      // onset or offset inside it cannot be placed. A contact in progress
      // ends without an offset, and the next onset needs an unloaded sample
      // first, as at the start of the record.
      if (loaded && std::isfinite(on_s)) contacts.push_back({on_s, std::nan("")});
      loaded = false;
      armed = false;
      on_s = std::nan("");
      continue;
    }
    if (!loaded) {
      if (f < off) {
        armed = true;
      } else if (f > on) {
        loaded = true;
        on_s = std::nan("");
        if (!armed) continue;
        double onset = t[i];
        if (i + 1 < n && std::isfinite(load[i + 1]) && load[i + 1] > f) {
          const double slope = (load[i + 1] - f) / (t[i + 1] - t[i]);
          onset = t[i] - f / slope;
        }
        on_s = std::clamp(onset, t[RampFoot(load, i, -1)], t[i]);
      }
    } else if (f < off) {
      loaded = false;
      armed = true;
      const size_t j = i - 1;  // the last loaded sample
      double offset = t[j];
      if (j > 0 && std::isfinite(load[j - 1]) && load[j - 1] > load[j]) {
        const double slope = (load[j - 1] - load[j]) / (t[j] - t[j - 1]);
        offset = t[j] + load[j] / slope;
      }
      if (std::isfinite(on_s)) contacts.push_back({on_s, std::clamp(offset, t[j], t[RampFoot(load, j, +1)])});
      on_s = std::nan("");
    }
  }
  // A contact still loaded when the record ends has an onset but no offset.
  if (loaded && std::isfinite(on_s)) contacts.push_back({on_s, std::nan("")});
  // Merge contacts separated by a too-short unloaded phase, then drop
  // contacts too short to be a stance.
  std::vector<Contact> merged;
  for (const Contact& c : contacts) {
    if (!merged.empty() && c.on_s - merged.back().off_s < min_phase_s) {
      merged.back().off_s = c.off_s;
    } else {
      merged.push_back(c);
    }
  }
  for (const Contact& c : merged) {
    if (c.off_s - c.on_s < min_phase_s) continue;  // false when off_s is NaN: kept
    onsets->push_back(c.on_s);
    if (std::isfinite(c.off_s)) offsets->push_back(c.off_s);
  }
}

// Local extrema of x (maxima if sign > 0): the extreme of a window of
// +-half_window samples, all finite, refined by a parabola through the
// neighbours.
std::vector<double> Extrema(const std::vector<double>& t, const std::vector<double>& x,
                            double sign, size_t half_window) {
  std::vector<double> out;
  const size_t n = x.size();
  if (n < 2 * half_window + 1) return out;
  for (size_t i = half_window; i + half_window < n; ++i) {
    const double v = sign * x[i];
    if (!std::isfinite(v)) continue;
    bool extreme = true;
    for (size_t k = i - half_window; k <= i + half_window && extreme; ++k) {
      const double w = sign * x[k];
      if (!std::isfinite(w) || w > v || (w == v && k < i)) extreme = false;
    }
    if (!extreme) continue;
    const double a = sign * x[i - 1], b = v, c = sign * x[i + 1];
    const double denom = a - 2.0 * b + c;
    double delta = denom < 0.0 ? 0.5 * (a - c) / denom : 0.0;
    delta = std::clamp(delta, -0.5, 0.5);
    const double dt = t[i + 1] - t[i];
    out.push_back(t[i] + delta * dt);
    i += half_window;  // the next extreme is at least a window away
  }
  return out;
}

GaitEvents ForceMatEvents(const PreprocessedSession& pre, const EventOptions& o) {
  const datasets::Session& s = *pre.source;
  GaitEvents ev;
  // On the recorded samples: an event is an instant, and the onset
  // extrapolation is exact on the recorded ramp (the 100 Hz copy would
  // bend it at every 65 Hz sample).
  const datasets::FootCop* feet[2] = {&s.cop.left, &s.cop.right};
  for (int side = 0; side < 2; ++side) {
    LoadEvents(s.cop.time_s, feet[side]->force_vt_n, o.force_on_n, o.force_off_n, o.min_phase_s,
               &ev.foot_strike_s[side], &ev.toe_off_s[side]);
  }
  return ev;
}

GaitEvents ProsthesisEvents(const PreprocessedSession& pre, const EventOptions& o) {
  GaitEvents ev;
  const int side = static_cast<int>(pre.source->meta.subject.prosthetic_side);
  LoadEvents(pre.prosthesis_time_s, pre.ankle_moment_raw_nm, o.moment_on_nm, o.moment_off_nm,
             o.min_phase_s, &ev.foot_strike_s[side], &ev.toe_off_s[side]);
  return ev;
}

GaitEvents MarkerEvents(const PreprocessedSession& pre, const EventOptions& o) {
  GaitEvents ev;
  const size_t n = pre.marker_time_s.size();
  const char* pelvis_roles[4] = {"LASI", "RASI", "LPSI", "RPSI"};
  std::vector<double> pelvis_ap(n, 0.0);
  for (const char* role : pelvis_roles) {
    const datasets::MarkerTrajectory* m = pre.MarkerForRole(role);
    for (size_t k = 0; k < n; ++k) pelvis_ap[k] += 0.25 * m->position_m[k].y;
  }
  const double rate = pre.source->meta.marker_rate_hz;
  const auto half_window = static_cast<size_t>(std::max(1.0, 0.5 * o.min_event_spacing_s * rate));
  for (int side = 0; side < 2; ++side) {
    const datasets::MarkerTrajectory* heel = pre.MarkerForRole(std::string(Prefix(side)) + "HEE");
    const datasets::MarkerTrajectory* toe = pre.MarkerForRole(std::string(Prefix(side)) + "TOE");
    if (toe == nullptr) toe = heel;
    std::vector<double> heel_rel(n), toe_rel(n);
    for (size_t k = 0; k < n; ++k) {
      heel_rel[k] = heel->position_m[k].y - pelvis_ap[k];
      toe_rel[k] = toe->position_m[k].y - pelvis_ap[k];
    }
    // Zeni 2008: strike at the heel's most anterior position relative to
    // the pelvis, toe-off at the toe's most posterior.
    ev.foot_strike_s[side] = Extrema(pre.marker_time_s, heel_rel, +1.0, half_window);
    ev.toe_off_s[side] = Extrema(pre.marker_time_s, toe_rel, -1.0, half_window);
  }
  return ev;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) {
    m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return m;
}

}  // namespace

const char* ToString(EventMethod method) {
  switch (method) {
    case EventMethod::kForceMat: return "forcemat";
    case EventMethod::kMarkers: return "markers";
    case EventMethod::kProsthesisLog: return "prosthesis";
    case EventMethod::kRecorded: return "recorded";
  }
  return "?";
}

EventMethod ParseEventMethod(const std::string& text) {
  if (text == "forcemat") return EventMethod::kForceMat;
  if (text == "markers") return EventMethod::kMarkers;
  if (text == "prosthesis") return EventMethod::kProsthesisLog;
  if (text == "recorded") return EventMethod::kRecorded;
  throw InputError("--events: '" + text + "' is not an event method; expected forcemat, markers, "
                   "prosthesis or recorded");
}

bool EventOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  if (!(force_on_n > force_off_n && force_off_n > 0.0))
    m << "force thresholds on " << force_on_n << " N, off " << force_off_n
      << " N; expected on > off > 0";
  else if (!(moment_on_nm > moment_off_nm && moment_off_nm > 0.0))
    m << "moment thresholds on " << moment_on_nm << " N·m, off " << moment_off_nm
      << " N·m; expected on > off > 0";
  else if (!(min_phase_s >= 0.0 && min_phase_s < 1.0))
    m << "min_phase_s = " << min_phase_s << ", expected in [0, 1)";
  else if (!(min_event_spacing_s > 0.0 && min_event_spacing_s < 2.0))
    m << "min_event_spacing_s = " << min_event_spacing_s << ", expected in (0, 2)";
  if (m.str().empty()) return true;
  if (error) *error = m.str();
  return false;
}

bool HasChannelsFor(const PreprocessedSession& pre, EventMethod method, std::string* why_not) {
  std::string why;
  switch (method) {
    case EventMethod::kForceMat:
      if (!pre.has_force) why = "cop.csv has no vertical force data (needed by --events forcemat)";
      break;
    case EventMethod::kProsthesisLog:
      if (pre.prosthesis_time_s.empty())
        why = "prosthesis.csv is empty or absent (needed by --events prosthesis)";
      break;
    case EventMethod::kRecorded:
      if (pre.source->recorded_events.empty())
        why = "the session has no recorded events (events.csv; needed by --events recorded)";
      break;
    case EventMethod::kMarkers: {
      if (pre.marker_time_s.empty()) {
        why = "markers.csv has no frames (needed by --events markers)";
        break;
      }
      for (const char* role : {"LASI", "RASI", "LPSI", "RPSI", "LHEE", "RHEE"}) {
        if (pre.MarkerForRole(role) == nullptr) {
          why = std::string("markers.csv has no marker for role ") + role +
                " (needed by --events markers; map it in session.toml [markers])";
          break;
        }
      }
      break;
    }
  }
  if (why.empty()) return true;
  if (why_not) *why_not = why;
  return false;
}

GaitEvents DetectEvents(const PreprocessedSession& pre, EventMethod method,
                        const EventOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("event options: " + why);
  if (!HasChannelsFor(pre, method, &why)) throw InputError(why);
  GaitEvents ev;
  switch (method) {
    case EventMethod::kForceMat: ev = ForceMatEvents(pre, options); break;
    case EventMethod::kMarkers: ev = MarkerEvents(pre, options); break;
    case EventMethod::kProsthesisLog: ev = ProsthesisEvents(pre, options); break;
    case EventMethod::kRecorded: ev = FromRecorded(pre.source->recorded_events); break;
  }
  size_t total = 0;
  for (int side = 0; side < 2; ++side) total += ev.foot_strike_s[side].size();
  if (total == 0) {
    throw InputError(std::string("no foot strikes found with --events ") + ToString(method) +
                     " (check the thresholds and that the channel holds walking data)");
  }
  return ev;
}

GaitEvents DetectEvents(const datasets::Session& session, EventMethod method,
                        const EventOptions& options) {
  const PreprocessedSession pre = Preprocess(session);
  return DetectEvents(pre, method, options);
}

std::vector<EventAgreement> CompareEvents(EventMethod a, const GaitEvents& ea, EventMethod b,
                                          const GaitEvents& eb, double max_distance_s) {
  std::vector<EventAgreement> out;
  for (int side = 0; side < 2; ++side) {
    for (int kind = 0; kind < 2; ++kind) {
      const std::vector<double>& va = kind == 0 ? ea.foot_strike_s[side] : ea.toe_off_s[side];
      const std::vector<double>& vb = kind == 0 ? eb.foot_strike_s[side] : eb.toe_off_s[side];
      if (va.empty() || vb.empty()) continue;
      EventAgreement r{a, b, SideName(side), kind == 0 ? "foot_strike" : "toe_off",
                       va.size(), vb.size(), 0, 0.0, 0.0, 0.0};
      std::vector<double> abs_diff;
      double sum = 0.0;
      for (double t : va) {
        auto it = std::lower_bound(vb.begin(), vb.end(), t);
        double best = std::numeric_limits<double>::infinity();
        if (it != vb.end()) best = *it - t;
        if (it != vb.begin() && std::abs(*(it - 1) - t) < std::abs(best)) best = *(it - 1) - t;
        if (std::abs(best) <= max_distance_s) {
          abs_diff.push_back(std::abs(best));
          sum += best;
        }
      }
      r.matched = abs_diff.size();
      if (!abs_diff.empty()) {
        r.median_abs_diff_s = Median(abs_diff);
        r.max_abs_diff_s = *std::max_element(abs_diff.begin(), abs_diff.end());
        r.mean_diff_s = sum / static_cast<double>(abs_diff.size());
      }
      out.push_back(r);
    }
  }
  return out;
}

GaitEvents FromRecorded(const std::vector<datasets::GaitEvent>& events) {
  GaitEvents ev;
  for (const datasets::GaitEvent& e : events) {
    const int side = static_cast<int>(e.side);
    (e.kind == datasets::EventKind::kFootStrike ? ev.foot_strike_s[side] : ev.toe_off_s[side])
        .push_back(e.time_s);
  }
  for (int side = 0; side < 2; ++side) {
    std::sort(ev.foot_strike_s[side].begin(), ev.foot_strike_s[side].end());
    std::sort(ev.toe_off_s[side].begin(), ev.toe_off_s[side].end());
  }
  return ev;
}

}  // namespace ankletune::gait
