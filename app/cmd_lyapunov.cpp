// `ankletune lyapunov SERIES.csv --column NAME --samples-per-stride N
//  [--strides K] [--delay auto|N] [--dim auto|N] [--short A:B] [--long A:B]
//  [--exclusion N] [--tracked S] [--bins B] [--fnn-threshold F] --json`:
// maximum Lyapunov exponents of one series (gait/lyapunov.h). The series is
// taken as already stride-normalised (N samples per stride); with --strides K
// the whole column is first resampled linearly to K × N samples (the column
// spans K strides, end point excluded: K × N samples pass unchanged). Prints JSON:
// delay, dim, lambda_s, lambda_l (1/stride), n_points, n_pairs, divergence
// (one value per sample offset), and the AMI/FNN curves when searched.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "ankletune_version.h"
#include "app/command.h"
#include "datasets/content_hash.h"
#include "datasets/csv_table.h"
#include "datasets/input_error.h"
#include "gait/lyapunov.h"
#include "gait/rosenstein.h"
#include "gait/stride_normalise.h"

namespace ankletune::app {
namespace {

using datasets::InputError;

struct LyapunovArgs {
  std::string input;
  std::string column;
  double samples_per_stride = 0.0;
  size_t strides = 0;  // 0: no resampling
  std::string delay = "auto";
  std::string dim = "auto";
  std::string short_range = "0:1";
  std::string long_range = "4:10";
  std::optional<size_t> exclusion;  // unset: one stride
  double tracked = 10.0;
  int bins = 16;
  double fnn_threshold = 0.01;
  bool json = false;
};

std::optional<size_t> AutoOrCount(const std::string& text, const char* option) {
  if (text == "auto") return std::nullopt;
  size_t used = 0;
  long value = -1;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || value < 1) {
    throw InputError(std::string(option) + ": '" + text + "' is neither 'auto' nor a whole number ≥ 1");
  }
  return static_cast<size_t>(value);
}

std::pair<double, double> Range(const std::string& text, const char* option) {
  const size_t colon = text.find(':');
  double a = NAN, b = NAN;
  if (colon != std::string::npos) {
    try {
      size_t ua = 0, ub = 0;
      a = std::stod(text.substr(0, colon), &ua);
      b = std::stod(text.substr(colon + 1), &ub);
      if (ua != colon || ub != text.size() - colon - 1) a = NAN;
    } catch (const std::exception&) {
      a = NAN;
    }
  }
  if (!std::isfinite(a) || !std::isfinite(b) || a < 0.0 || !(b > a)) {
    throw InputError(std::string(option) + ": '" + text + "' is not A:B strides with 0 ≤ A < B");
  }
  return {a, b};
}

void Run(const LyapunovArgs& a) {
  const datasets::CsvTable table = datasets::ReadCsv(a.input);
  const std::vector<double>& column = table.Column(a.column);
  // A gap is not a number to embed: name the first one.
  for (size_t i = 0; i < column.size(); ++i) {
    if (!std::isfinite(column[i])) {
      throw InputError(a.input + ":" + std::to_string(table.line_of_row[i]) + ": column '" +
                       a.column + "': empty or non-finite value inside the series");
    }
  }
  if (column.size() < 2) throw InputError(a.input + ": column '" + a.column + "' has fewer than 2 values");

  gait::LyapunovOptions o;
  o.samples_per_stride = a.samples_per_stride;
  o.delay = AutoOrCount(a.delay, "--delay");
  o.dim = AutoOrCount(a.dim, "--dim");
  std::tie(o.short_from, o.short_to) = Range(a.short_range, "--short");
  std::tie(o.long_from, o.long_to) = Range(a.long_range, "--long");
  o.exclusion_samples = a.exclusion;
  o.tracked_strides = a.tracked;
  o.ami.bins = a.bins;
  o.fnn.threshold = a.fnn_threshold;
  std::string why;
  if (!o.IsValid(&why)) throw InputError(why);

  std::vector<double> x = column;
  if (a.strides > 0) {
    const double n = static_cast<double>(a.strides) * a.samples_per_stride;
    x = gait::ResampleStrideSeries(column, static_cast<size_t>(std::lround(n)));
  }
  const gait::LyapunovResult r = gait::ComputeLyapunov(x, o);

  nlohmann::json j;
  j["tool_version"] = ANKLETUNE_VERSION;
  j["input"] = {{"file", std::filesystem::absolute(a.input).lexically_normal().string()},
                {"fnv1a64", datasets::HashFileFnv1a64(a.input)},
                {"column", a.column}};
  j["samples_per_stride"] = a.samples_per_stride;
  j["resampled_to_strides"] = a.strides > 0 ? nlohmann::json(a.strides) : nlohmann::json(nullptr);
  j["delay"] = r.delay;
  j["delay_source"] = r.delay_auto ? "ami_first_minimum" : "fixed";
  j["dim"] = r.dim;
  j["dim_source"] = r.dim_auto ? "fnn" : "fixed";
  j["lambda_s"] = r.lambda_s;
  j["lambda_l"] = r.lambda_l;
  j["short_range_strides"] = {o.short_from, o.short_to};
  j["long_range_strides"] = {o.long_from, o.long_to};
  gait::DivergenceOptions used;
  used.samples_per_stride = o.samples_per_stride;
  used.exclusion_samples = o.exclusion_samples;
  j["exclusion_samples"] = used.exclusion();
  j["tracked_strides"] = o.tracked_strides;
  j["n_points"] = r.n_points;
  j["n_pairs"] = r.n_pairs;
  j["divergence"] = r.divergence;
  if (!r.ami.empty()) j["ami"] = r.ami;
  if (!r.fnn_fraction.empty()) j["fnn_fraction"] = r.fnn_fraction;
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("delay %zu (%s), dim %zu (%s), lambda_s %.4f /stride, lambda_l %.4f /stride, "
                "%zu points, %zu pairs\n",
                r.delay, r.delay_auto ? "AMI" : "fixed", r.dim, r.dim_auto ? "FNN" : "fixed",
                r.lambda_s, r.lambda_l, r.n_points, r.n_pairs);
  }
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<LyapunovArgs>();
  CLI::App* cmd = root.add_subcommand(
      "lyapunov", "Maximum Lyapunov exponents (AMI delay, FNN dimension, Rosenstein) of one series");
  cmd->add_option("series", args->input, "CSV file with a header row")->required()->check(CLI::ExistingFile);
  cmd->add_option("--column", args->column, "column holding the series")->required();
  cmd->add_option("--samples-per-stride", args->samples_per_stride,
                  "samples per stride of the (normalised) series")
      ->required()
      ->check(CLI::Range(2.0, 1e6));
  cmd->add_option("--strides", args->strides,
                  "resample the whole column to K strides = K x N samples first, the paper's "
                  "convention: the column spans K strides, its end point (the next stride's "
                  "start) excluded, so a column of K x N samples passes unchanged (default: none)");
  cmd->add_option("--delay", args->delay, "auto (first AMI minimum) or samples")->capture_default_str();
  cmd->add_option("--dim", args->dim, "auto (false nearest neighbours) or a dimension")->capture_default_str();
  cmd->add_option("--short", args->short_range, "λ_S fit range A:B in strides")->capture_default_str();
  cmd->add_option("--long", args->long_range, "λ_L fit range A:B in strides")->capture_default_str();
  cmd->add_option("--exclusion", args->exclusion,
                  "Theiler window in samples: neighbours k of j need |j - k| > N; 0 allowed "
                  "(default: one stride, round(--samples-per-stride))");
  cmd->add_option("--tracked", args->tracked, "strides each neighbour pair is followed")->capture_default_str();
  cmd->add_option("--bins", args->bins, "AMI histogram bins")->capture_default_str();
  cmd->add_option("--fnn-threshold", args->fnn_threshold,
                  "false-neighbour fraction accepted for the dimension")->capture_default_str();
  cmd->add_flag("--json", args->json, "print the full result as JSON");
  cmd->callback([args] { Run(*args); });
}

const CommandRegistrar reg("lyapunov", &Setup);

}  // namespace
}  // namespace ankletune::app
