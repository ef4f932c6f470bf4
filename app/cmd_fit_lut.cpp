// `ankletune fit-lut SWEEP.csv [MORE.csv ...] --out DIR [--grid NxM]
//  [--robust huber|cauchy|none] [-v]`: fit LUT1 and its inversions LUT2/LUT3
// from bench calibration sweeps (ident/lut_fit.h) and write DIR/lut.json,
// lut1.csv, lut2.csv, lut3.csv, fit_report.json (ident/lut_io.h) atomically.
// Progress lines go to stderr; -v adds Ceres' per-iteration summaries.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "datasets/input_error.h"
#include "datasets/output_guard.h"
#include "datasets/sweep_io.h"
#include "ident/lut_fit.h"
#include "ident/lut_io.h"

namespace ankletune::app {
namespace {

struct FitLutArgs {
  std::vector<std::string> sweeps;
  std::string out;
  std::string grid = "24x24";
  std::string robust = "huber";
  std::string branch = "mean";
  bool verbose = false;
  bool force = false;
};

void ParseGrid(const std::string& text, ident::LutFitOptions* o) {
  int nx = 0, ny = 0;
  char sep = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &nx, &sep, &ny, &extra) != 3 ||
      (sep != 'x' && sep != 'X')) {
    throw datasets::InputError("--grid '" + text + "': expected NxM, e.g. 24x24");
  }
  o->grid_x = nx;
  o->grid_y = ny;
}

void Run(const FitLutArgs& a) {
  datasets::OutputGuard guard(a.force);
  for (const auto& s : a.sweeps) guard.Input(s, "sweep");
  guard.OutputDirectory("--out", a.out).Check();
  ident::LutFitOptions options;
  ParseGrid(a.grid, &options);
  if (a.robust == "huber") {
    options.robust = ident::RobustLoss::kHuber;
  } else if (a.robust == "cauchy") {
    options.robust = ident::RobustLoss::kCauchy;
  } else if (a.robust == "none") {
    options.robust = ident::RobustLoss::kNone;
  } else {
    throw datasets::InputError("--robust '" + a.robust + "': expected huber, cauchy or none");
  }
  if (a.branch == "mean") {
    options.branch_export = ident::BranchExport::kMean;
  } else if (a.branch == "loading") {
    options.branch_export = ident::BranchExport::kLoading;
  } else if (a.branch == "unloading") {
    options.branch_export = ident::BranchExport::kUnloading;
  } else {
    throw datasets::InputError("--branch '" + a.branch + "': expected mean, loading or unloading");
  }
  std::string error;
  if (!options.IsValid(&error)) throw datasets::InputError(error);
  options.verbose = a.verbose;
  options.progress = [](const std::string& line) { std::fprintf(stderr, "fit-lut: %s\n", line.c_str()); };

  std::vector<datasets::CalibrationSweep> sweeps;
  for (const auto& path : a.sweeps) {
    datasets::SweepReadReport report;
    sweeps.push_back(datasets::ReadSweep(path, &report));
    std::fprintf(stderr, "fit-lut: read %s: %zu rows, %zu with NaN (skipped)\n", path.c_str(),
                 report.rows, report.nan_rows);
  }
  const ident::LutFitResult result = ident::FitLut(sweeps, options);
  ident::WriteLutOutputs(a.out, result);
  const ident::LutFitReport& r = result.report;
  std::printf(
      "wrote %s: lut.json lut1.csv lut2.csv lut3.csv fit_report.json\n"
      "samples %zu (NaN rows skipped %zu, outliers %zu), rms %.3f N·m, cv rms %.3f N·m, "
      "smoothness %.3g\n"
      "min dM/dx %.4g N·m/mm, hysteresis gap %.3f N·m, inversion round trip %.2g N·m, "
      "covered nodes %zu/%d, %.2f s\n",
      a.out.c_str(), r.n_samples, r.n_nan_rows, r.n_outliers, r.rms_nm, r.cv_rms_nm,
      r.smoothness_weight, r.min_dM_dx_nm_per_m * 1e-3, r.hysteresis_gap_nm,
      r.inversion_max_err_nm, r.n_covered_nodes,
      static_cast<int>(result.lut1.x.count) * result.lut1.y.count, r.fit_time_s);
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<FitLutArgs>();
  CLI::App* cmd = root.add_subcommand(
      "fit-lut", "Fit the ankle moment LUT1 and its inversions LUT2/LUT3 from calibration sweeps");
  cmd->add_option("sweeps", args->sweeps, "calibration sweep CSV files")->required();
  cmd->add_option("--out", args->out, "output directory (replaced atomically; refused if it holds files no ankletune command wrote, unless --force)")->required();
  cmd->add_option("--grid", args->grid, "LUT1 / spline grid NxM (4..32 each)")->capture_default_str();
  cmd->add_option("--robust", args->robust, "robust loss: huber, cauchy or none")->capture_default_str();
  cmd->add_option("--branch", args->branch, "exported branch: mean, loading or unloading")
      ->capture_default_str();
  cmd->add_flag("-v,--verbose", args->verbose, "print Ceres' iteration summaries");
  cmd->add_flag("--force", args->force, "replace an existing output directory even if it holds files no ankletune command wrote");
  cmd->callback([args] { Run(*args); });
}

static CommandRegistrar reg("fit-lut", &Setup);

}  // namespace
}  // namespace ankletune::app
