// The paper's preprocessing chain (see pipeline.h).
#include "gait/pipeline.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "datasets/input_error.h"
#include "gait/butterworth.h"
#include "gait/filtfilt.h"
#include "gait/signal.h"

namespace ankletune::gait {
namespace {

bool SpecValid(const FilterSpec& f, const char* name, double rate_hz, std::ostringstream* m) {
  if (f.order < 1 || f.order > 10 || !(f.cutoff_hz > 0.0) ||
      (rate_hz > 0.0 && !(f.cutoff_hz < 0.5 * rate_hz))) {
    *m << name << ": order " << f.order << ", cutoff " << f.cutoff_hz
       << " Hz; expected order 1..10 and 0 < cutoff < rate/2";
    if (rate_hz > 0.0) *m << " (rate " << rate_hz << " Hz)";
    return false;
  }
  return true;
}

std::vector<double> Filter(const FilterSpec& f, double rate_hz, const std::vector<double>& x,
                           const char* what) {
  try {
    return FiltFiltFinite(ButterworthLowPass(f.order, f.cutoff_hz, rate_hz), x);
  } catch (const std::invalid_argument& e) {
    throw datasets::InputError(std::string(what) + ": " + e.what());
  }
}

}  // namespace

bool PipelineParameters::IsValid(std::string* error) const {
  std::ostringstream m;
  const bool ok = SpecValid(kinematics, "kinematics filter", 0.0, &m) &&
                  SpecValid(prosthesis, "prosthesis filter", 0.0, &m) &&
                  SpecValid(ankle_velocity, "ankle velocity filter", 0.0, &m) &&
                  SpecValid(com_for_lyapunov, "CoM filter", 0.0, &m);
  if (ok && cop_moving_average < 1) m << "cop_moving_average = 0, expected >= 1";
  if (ok && !(force_mat_resample_hz > 0.0))
    m << "force_mat_resample_hz = " << force_mat_resample_hz << ", expected > 0";
  if (m.str().empty()) return true;
  if (error) *error = m.str();
  return false;
}

const datasets::MarkerTrajectory* PreprocessedSession::MarkerForRole(
    const std::string& role) const {
  if (source == nullptr) return nullptr;
  const datasets::MarkerTrajectory* raw = source->MarkerForRole(role);
  if (raw == nullptr) return nullptr;
  const auto index = static_cast<size_t>(raw - source->markers.markers.data());
  return index < markers.size() ? &markers[index] : nullptr;
}

PreprocessedSession Preprocess(const datasets::Session& session,
                               const PipelineParameters& parameters) {
  std::string why;
  if (!parameters.IsValid(&why)) throw datasets::InputError("pipeline parameters: " + why);
  PreprocessedSession pre;
  pre.source = &session;
  pre.parameters = parameters;
  const datasets::SessionMeta& meta = session.meta;

  const datasets::ProsthesisLog& log = session.prosthesis;
  if (log.size() > 0) {
    const double rate = meta.prosthesis_rate_hz;
    std::ostringstream m;
    if (!SpecValid(parameters.prosthesis, "prosthesis filter", rate, &m) ||
        !SpecValid(parameters.ankle_velocity, "ankle velocity filter", rate, &m)) {
      throw datasets::InputError(m.str());
    }
    pre.prosthesis_time_s = log.time_s;
    pre.ankle_angle_rad = Filter(parameters.prosthesis, rate, log.ankle_angle_rad,
                                 "prosthesis.csv ankle_angle_deg");
    pre.ankle_moment_nm = Filter(parameters.prosthesis, rate, log.ankle_moment_nm,
                                 "prosthesis.csv ankle_moment_nm");
    // Paper: velocity = time derivative of the recorded angle, then filtered.
    pre.ankle_velocity_rad_per_s =
        Filter(parameters.ankle_velocity, rate, FirstDifference(log.ankle_angle_rad, 1.0 / rate),
               "ankle angular velocity");
    pre.ankle_moment_raw_nm = log.ankle_moment_nm;
  }

  if (session.markers.size() > 0) {
    const double rate = meta.marker_rate_hz;
    std::ostringstream m;
    if (!SpecValid(parameters.kinematics, "kinematics filter", rate, &m)) {
      throw datasets::InputError(m.str());
    }
    pre.marker_time_s = session.markers.time_s;
    const size_t n = session.markers.size();
    std::vector<double> axis(n);
    for (const datasets::MarkerTrajectory& raw : session.markers.markers) {
      datasets::MarkerTrajectory f{raw.name, std::vector<datasets::Vec3>(n)};
      for (int c = 0; c < 3; ++c) {
        for (size_t k = 0; k < n; ++k) {
          const datasets::Vec3& p = raw.position_m[k];
          axis[k] = c == 0 ? p.x : (c == 1 ? p.y : p.z);
        }
        const std::vector<double> y =
            Filter(parameters.kinematics, rate, axis, ("markers.csv " + raw.name).c_str());
        for (size_t k = 0; k < n; ++k) {
          (c == 0 ? f.position_m[k].x : (c == 1 ? f.position_m[k].y : f.position_m[k].z)) = y[k];
        }
      }
      pre.markers.push_back(std::move(f));
    }
  }

  const datasets::CopTrack& cop = session.cop;
  if (cop.size() >= 2) {
    pre.cop_time_s = UniformTime(cop.time_s.front(), cop.time_s.back(),
                                 parameters.force_mat_resample_hz);
    const datasets::FootCop* feet[2] = {&cop.left, &cop.right};
    for (int side = 0; side < 2; ++side) {
      datasets::FootCop& out = pre.cop[side];
      out.force_vt_n = ResampleLinear(cop.time_s, feet[side]->force_vt_n, pre.cop_time_s);
      out.cop_ml_m = MovingAverage(ResampleLinear(cop.time_s, feet[side]->cop_ml_m, pre.cop_time_s),
                                   parameters.cop_moving_average);
      out.cop_ap_m = MovingAverage(ResampleLinear(cop.time_s, feet[side]->cop_ap_m, pre.cop_time_s),
                                   parameters.cop_moving_average);
      if (parameters.smooth_force) {
        out.force_vt_n = MovingAverage(out.force_vt_n, parameters.cop_moving_average);
      }
      for (double f : feet[side]->force_vt_n) {
        if (f > 0.0) pre.has_force = true;
      }
    }
  }
  return pre;
}

}  // namespace ankletune::gait
