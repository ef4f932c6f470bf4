// Figures and tables of a tuning result (result.json, tuning/tune_job.h),
// one set per run, titled by the run's terrain(s):
//   history: cost per evaluation and best so far, on a linear axis (a log
//     axis only when the costs span more than a factor 20, then with 1-2-5
//     ticks), so costs of 2.7-3.2 are spread over the panel;
//   landscape: K_d on the x axis against each other tuned variable (one
//     panel each), points coloured by cost with a numbered colour bar, the
//     optimum marked; with K_d alone, the cost against K_d;
//   tables: optimum and costs, titled "<terrain>".
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "reports/plot.h"
#include "reports/result_set.h"
#include "reports/tables.h"

namespace ankletune::reports {

struct TuningRunData {
  std::string terrain;                 // "63 kN/m", "63 kN/m + 25 kN/m (shared)", "synthetic"
  std::vector<std::string> variables;  // tuned, K_d first when tuned
  std::vector<double> optimum;         // per variable
  std::vector<double> index, cost;     // finite-cost evaluations
  std::vector<std::vector<double>> x;  // [variable][evaluation], NaN when absent
  std::vector<std::pair<std::string, double>> costs;  // run.cost {tuned, tc, ...}
  // run.fresh_seed_statistics: (terrain, "beats AC20 by 0.050 ± 0.025 (p = 0.10, 6 seeds)")
  std::vector<std::pair<std::string, std::string>> fresh_seed_summary;
};

struct TuningData {
  std::string src, stride_rule, job_sha;
  std::vector<TuningRunData> runs;
  std::vector<std::string> problems;   // runs that could not be read, and why
};

// "63" → "63 kN/m", "rigid" → "rigid", ["63", "25"] → "63 kN/m + 25 kN/m (shared)".
std::string TuningTerrainTitle(const std::vector<std::string>& terrains);

TuningData ReadTuning(const ResultDir& r);

std::vector<Plot> TuningPlots(const TuningData& d, const std::function<std::string(const std::string&)>& name,
                              std::vector<std::string>* notes);
std::vector<Table> TuningTables(const TuningData& d, double alpha);

}  // namespace ankletune::reports
