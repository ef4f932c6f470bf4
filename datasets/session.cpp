#include "datasets/session.h"

namespace ankletune::datasets {

const MarkerTrajectory* MarkerSet::Find(const std::string& name) const {
  for (const auto& m : markers) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

MarkerTrajectory* MarkerSet::Find(const std::string& name) {
  for (auto& m : markers) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const MarkerTrajectory* Session::MarkerForRole(const std::string& role) const {
  const auto it = meta.marker_map.find(role);
  return markers.Find(it == meta.marker_map.end() ? role : it->second);
}

size_t GapReport::frames_filled() const {
  size_t n = 0;
  for (const auto& g : filled) n += g.length_frames;
  return n;
}

size_t GapReport::frames_left() const {
  size_t n = 0;
  for (const auto& g : left) n += g.length_frames;
  return n;
}

const char* ToString(Side side) { return side == Side::kLeft ? "left" : "right"; }

const char* ToString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kTibia: return "tibia";
    case ControllerKind::kAdmittance: return "admittance";
    case ControllerKind::kNone: return "none";
  }
  return "none";
}

const char* ToString(EventKind kind) {
  return kind == EventKind::kFootStrike ? "foot_strike" : "toe_off";
}

}  // namespace ankletune::datasets
