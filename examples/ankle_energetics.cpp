// A person's ankle power and work per stride (Moore, Hnat & van den Bogert
// 2015, PeerJ 3:e918, subject 15, 79.4 kg, treadmill at 0.80 m/s, in
// ANKLETUNE_REALDATA_DIR), and, for the cells asked, the simulated
// prosthetic ankle's beside it every 2 % of the stride.
//
// Joint power P = M_pf * d(theta_pf)/dt (plantarflexion moment and angle
// both positive in plantarflexion; the angle's rate by central differences
// at the recording's 100 Hz), per stride from a left heel strike to the next
// (the recording's own events). Work per stride: net = integral of P,
// positive = integral of max(P, 0), negative = integral of min(P, 0), per kg
// of body mass. The walker's P comes from the simulated session's 1 kHz
// prosthesis state (sim/gait_monitor.h, the mean of P over each 1 % of the
// stride), so a vibration's net power counts. The load share is the foot's
// share of both feet's vertical load weighted by the positive ankle power
// while the foot carries load: how much of the body it still carries while
// its ankle pushes.
//
// The stride is split where a person's ankle work is (Winter 1983, "Energy
// generation and absorption at the ankle and knee during fast, natural, and
// slow cadences", Clin Orthop 175:147): A1 from the strike to the end of the
// loading plantarflexion's absorption, A2 the controlled dorsiflexion up to
// the stance's largest dorsiflexion (absorption), A3 push-off from there to
// toe-off (generation), and swing.
//
//   ankle_energetics [strides] [seed] [--healthy] [--pre-swing]
//                    [--terminal-swing] [--own-belt] [CELL...]
//     without cells: the person only (figures in sim/README.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "datasets/csv_table.h"
#include "examples/sim_cell.h"
#include "sim/simulate.h"

namespace {

constexpr double kMooreMassKg = 79.4;
constexpr double kDeg = 57.29577951308232;
constexpr int kBins = 51;  // 0, 2, ..., 100 % of the stride

// One side's mean stride every 2 % and its work per stride.
struct AnkleStride {
  double power_w_per_kg[kBins] = {};
  double moment_nm_per_kg[kBins] = {};
  double angle_deg[kBins] = {};  // dorsiflexion positive
  double net_j_per_kg = 0.0, positive_j_per_kg = 0.0, negative_j_per_kg = 0.0;
  double peak_w_per_kg = 0.0;    // mean over strides of each stride's peak
  double push_off_load_share = 0.0;  // the foot's load share, weighted by P > 0
  double stride_s = 0.0, stance_percent = 0.0, speed_m_per_s = 0.0;
  int strides = 0;
};

bool ReadPerson(const std::string& dir, AnkleStride* out) {
  const ankletune::datasets::CsvTable data = ankletune::datasets::ReadCsv(dir + "/moore2013_UnpertPre_data.csv");
  const ankletune::datasets::CsvTable events = ankletune::datasets::ReadCsv(dir + "/moore2013_UnpertPre_event.csv");
  const std::vector<double>& t = data.Column("time");
  const std::vector<double>& a = data.Column("LeftAnklePlantarFlexionAngle");
  const std::vector<double>& v = data.Column("LeftBeltSpeed");
  const std::vector<double>& fl = data.Column("LeftGRF_y");
  const std::vector<double>& fr = data.Column("RightGRF_y");
  std::vector<double> m = data.Column("LeftAnklePlantarFlexionMoment");
  for (double& x : m) x /= kMooreMassKg;
  if (t.size() < 3) return false;
  std::vector<double> p(t.size(), 0.0);
  for (size_t i = 1; i + 1 < t.size(); ++i) p[i] = m[i] * (a[i + 1] - a[i - 1]) / (t[i + 1] - t[i - 1]);
  const std::vector<double>& strikes = events.Column("lhs");
  const std::vector<double>& offs = events.Column("lto");
  auto at = [&](const std::vector<double>& x, double time) {
    const size_t i = std::min<size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin(), t.size() - 1);
    const size_t i0 = i == 0 ? 0 : i - 1;
    const double w = t[i] > t[i0] ? (time - t[i0]) / (t[i] - t[i0]) : 0.0;
    return (1.0 - w) * x[i0] + w * x[i];
  };
  for (size_t k = 0; k + 1 < strikes.size(); ++k) {
    const double a0 = strikes[k], b0 = strikes[k + 1];
    if (a0 < t[1] || b0 > t[t.size() - 2]) continue;
    const auto to = std::upper_bound(offs.begin(), offs.end(), a0);
    if (to == offs.end() || *to > b0) continue;
    double net = 0.0, pos = 0.0, neg = 0.0, peak = 0.0, speed = 0.0, share = 0.0, stance_pos = 0.0;
    int n = 0;
    for (size_t i = 1; i + 1 < t.size(); ++i) {
      if (t[i] < a0 || t[i] >= b0) continue;
      const double dt = 0.5 * (t[i + 1] - t[i - 1]);
      net += p[i] * dt;
      (p[i] > 0.0 ? pos : neg) += p[i] * dt;
      const double load = std::max(fl[i], 0.0) + std::max(fr[i], 0.0);
      if (p[i] > 0.0 && fl[i] > 0.0) {
        share += p[i] * dt * fl[i] / load;
        stance_pos += p[i] * dt;
      }
      peak = std::max(peak, p[i]);
      speed += v[i];
      ++n;
    }
    for (int j = 0; j < kBins; ++j) {
      const double x = a0 + (b0 - a0) * j / (kBins - 1);
      out->power_w_per_kg[j] += at(p, x);
      out->moment_nm_per_kg[j] += at(m, x);
      out->angle_deg[j] += -at(a, x) * kDeg;
    }
    out->net_j_per_kg += net;
    out->positive_j_per_kg += pos;
    out->negative_j_per_kg += neg;
    out->peak_w_per_kg += peak;
    out->push_off_load_share += stance_pos > 0.0 ? share / stance_pos : 0.0;
    out->stride_s += b0 - a0;
    out->stance_percent += 100.0 * (*to - a0) / (b0 - a0);
    out->speed_m_per_s += n > 0 ? speed / n : 0.0;
    ++out->strides;
  }
  const int n = std::max(out->strides, 1);
  for (int j = 0; j < kBins; ++j) {
    out->power_w_per_kg[j] /= n;
    out->moment_nm_per_kg[j] /= n;
    out->angle_deg[j] /= n;
  }
  for (double* x : {&out->net_j_per_kg, &out->positive_j_per_kg, &out->negative_j_per_kg, &out->peak_w_per_kg,
                    &out->push_off_load_share, &out->stride_s, &out->stance_percent, &out->speed_m_per_s})
    *x /= n;
  return out->strides > 0;
}

AnkleStride FromWalker(const ankletune::sim::SimulationResult& r, double mass_kg) {
  AnkleStride out;
  const auto& c = r.summary.checks;
  const auto& k = c.curves;
  if (k.ankle_power_w.empty()) return out;
  for (int j = 0; j < kBins; ++j) {
    out.power_w_per_kg[j] = k.ankle_power_w[2 * j] / mass_kg;
    out.moment_nm_per_kg[j] = k.ankle_moment_nm[0][2 * j] / mass_kg;
    out.angle_deg[j] = k.ankle_rad[0][2 * j] * kDeg;
  }
  out.net_j_per_kg = c.mean_net_ankle_work_j / mass_kg;
  out.positive_j_per_kg = c.mean_positive_ankle_work_j / mass_kg;
  out.negative_j_per_kg = c.mean_negative_ankle_work_j / mass_kg;
  out.peak_w_per_kg = c.mean_peak_ankle_power_w / mass_kg;
  out.push_off_load_share = c.mean_push_off_load_share;
  out.stride_s = r.summary.mean_stride_time_s;
  out.stance_percent = c.mean_stance_percent;
  out.speed_m_per_s = r.summary.mean_speed_m_per_s;
  out.strides = r.summary.strides;
  return out;
}

// Work (J/kg) of the mean power curve in A1, A2, A3 and swing: A1 ends at
// the first zero crossing of P after 2 %, A2 at the largest dorsiflexion
// before toe-off, A3 at toe-off.
void Phases(const AnkleStride& s, double out[4]) {
  const int off = std::clamp(static_cast<int>(std::lround(s.stance_percent / 2.0)), 2, kBins - 1);
  int a1 = 1;
  while (a1 < off && !(s.power_w_per_kg[a1] < 0.0 && s.power_w_per_kg[a1 + 1] >= 0.0)) ++a1;
  if (a1 >= off) a1 = 1;
  int a2 = a1;
  for (int j = a1; j <= off; ++j) if (s.angle_deg[j] > s.angle_deg[a2]) a2 = j;
  const int ends[4] = {a1, a2, off, kBins - 1};
  const double dt = s.stride_s * 0.02;
  int j0 = 0;
  for (int ph = 0; ph < 4; ++ph) {
    out[ph] = 0.0;
    for (int j = j0; j < ends[ph]; ++j) out[ph] += 0.5 * (s.power_w_per_kg[j] + s.power_w_per_kg[j + 1]) * dt;
    j0 = ends[ph];
  }
}

void PrintSummary(const char* name, const AnkleStride& s, double mass_kg) {
  double ph[4];
  Phases(s, ph);
  std::printf(
      "| %s | %d | %.2f | %.2f | %.0f | %.3f (%.1f J) | %.3f | %.3f | %.2f (%.0f W) | %.3f / %.3f / %.3f / %.3f | "
      "%.2f |\n",
      name, s.strides, s.speed_m_per_s, s.stride_s, s.stance_percent, s.net_j_per_kg, s.net_j_per_kg * mass_kg,
      s.positive_j_per_kg, s.negative_j_per_kg, s.peak_w_per_kg, s.peak_w_per_kg * mass_kg, ph[0], ph[1], ph[2],
      ph[3], s.push_off_load_share);
}

}  // namespace

int main(int argc, char** argv) {
  ankletune::examples::CellArgs args;
  if (!ankletune::examples::ParseCellArgs(argc, argv, "ankle_energetics", {}, false, &args)) return 2;
  const int strides = args.strides;
  const std::uint64_t seed = args.seed;
  const auto& flags = args.flags;
  const auto& cells = args.cells;
  AnkleStride person;
  bool read = false;
  try {
    read = ReadPerson(ANKLETUNE_REALDATA_DIR, &person);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ankle_energetics: %s\n", e.what());
  }
  if (!read) {
    std::fprintf(stderr, "ankle_energetics: cannot read the Moore et al. 2015 recording in %s\n",
                 ANKLETUNE_REALDATA_DIR);
    return 1;
  }
  std::printf(
      "| ankle | strides | speed m/s | stride s | stance %% | net J/kg | positive J/kg | negative J/kg | "
      "peak W/kg | A1 / A2 / A3 / swing J/kg | load share at P > 0 |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  PrintSummary("person (Moore 2015, left)", person, kMooreMassKg);
  std::vector<AnkleStride> walkers;
  for (const auto& cell : cells) {
    const auto config = ankletune::examples::MakeCellConfig(cell, strides, seed, flags);
    const auto result = ankletune::sim::Simulate(config);
    walkers.push_back(FromWalker(result, config.subject.mass_kg));
    const std::string name = "walker " + cell.controller + " " + cell.terrain +
                             (result.summary.fell ? " (fell: " + result.summary.fall_reason + ")" : "");
    PrintSummary(name.c_str(), walkers.back(), config.subject.mass_kg);
  }
  std::printf("\n%% stride | person P W/kg, M N·m/kg, angle deg");
  for (const auto& cell : cells) std::printf(" | %s %s P, M, angle", cell.controller.c_str(), cell.terrain.c_str());
  std::printf("\n");
  for (int j = 0; j < kBins; ++j) {
    std::printf("%3d | %6.2f %5.2f %6.1f", 2 * j, person.power_w_per_kg[j], person.moment_nm_per_kg[j],
                person.angle_deg[j]);
    for (const AnkleStride& w : walkers)
      std::printf(" | %6.2f %5.2f %6.1f", w.power_w_per_kg[j], w.moment_nm_per_kg[j], w.angle_deg[j]);
    std::printf("\n");
  }
  return 0;
}
