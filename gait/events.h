// Gait events (foot strike, toe-off) per foot from three independent sources:
//   kForceMat       vertical force of each foot's belt crossing a threshold
//                   with hysteresis; the crossing is extrapolated back (or
//                   forward) to the force onset along the local slope. A
//                   NaN force (load the import could not give to one foot)
//                   is unknown: no onset right after it, no offset inside it.
//   kMarkers        coordinate-based (Zeni, Richards & Higginson 2008, Gait
//                   Posture 27:710): foot strike at the maximum of the heel's
//                   AP position relative to the pelvis centroid, toe-off at
//                   the minimum of the toe's (heel's when no toe marker).
//   kProsthesisLog  the prosthesis' own ankle moment: strike at moment onset,
//                   toe-off at moment offset (prosthetic side only).
//   kRecorded       the session's recorded events (events.csv: a C3D EVENT
//                   group or an events CSV kept by the import), as they are.
// Times are in s on the session's clock. Signals are expected preprocessed
// (gait/pipeline.h); DetectEvents(Session, ...) runs Preprocess itself.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "datasets/session.h"

namespace ankletune::gait {

struct PreprocessedSession;

enum class EventMethod { kForceMat, kMarkers, kProsthesisLog, kRecorded };

const char* ToString(EventMethod method);
// "forcemat" | "markers" | "prosthesis" | "recorded"; throws
// datasets::InputError otherwise.
EventMethod ParseEventMethod(const std::string& text);

struct GaitEvents {
  // Indexed by static_cast<int>(datasets::Side): 0 left, 1 right. Sorted.
  std::vector<double> foot_strike_s[2];
  std::vector<double> toe_off_s[2];
};

struct EventOptions {
  // Force mat: loaded when F > on, unloaded when F < off (hysteresis).
  double force_on_n = 30.0;
  double force_off_n = 15.0;
  // Contacts or swings shorter than this are merged away as noise.
  double min_phase_s = 0.15;
  // Markers: extrema must be at least this far apart.
  double min_event_spacing_s = 0.4;
  // Prosthesis: plantarflexion moment onset/offset levels (N·m).
  double moment_on_nm = 4.0;
  double moment_off_nm = 2.0;
  bool IsValid(std::string* error) const;
};

// Throws datasets::InputError when the channel the method needs is missing
// ("markers.csv has no LHEE marker (role LHEE)", "cop.csv has no force data",
// "prosthesis.csv is empty") or no event is found.
GaitEvents DetectEvents(const datasets::Session& session, EventMethod method,
                        const EventOptions& options = {});
GaitEvents DetectEvents(const PreprocessedSession& pre, EventMethod method,
                        const EventOptions& options = {});

// Whether the session has what `method` needs (and for which sides).
bool HasChannelsFor(const PreprocessedSession& pre, EventMethod method,
                    std::string* why_not = nullptr);

// How two methods' events agree: each event of `a` matched to the nearest
// event of `b` of the same side and kind within max_distance_s.
struct EventAgreement {
  EventMethod a, b;
  std::string side, kind;   // "left"/"right", "foot_strike"/"toe_off"
  size_t n_a = 0, n_b = 0, matched = 0;
  double median_abs_diff_s = 0.0, max_abs_diff_s = 0.0, mean_diff_s = 0.0;  // b - a
};
std::vector<EventAgreement> CompareEvents(EventMethod a, const GaitEvents& ea,
                                          EventMethod b, const GaitEvents& eb,
                                          double max_distance_s = 0.3);

// Sorted recorded events of one side and kind (Session::recorded_events).
GaitEvents FromRecorded(const std::vector<datasets::GaitEvent>& events);

}  // namespace ankletune::gait
