// One evaluation of the tuning cost at a parameter vector, and the store
// that checkpoints every evaluation so a killed job resumes without
// repeating work.
//
// An evaluation is identified by its key: a hash of the parameter vector
// (printed with 17 significant digits) and the seeds it used. The store
// writes one JSON file per record through WriteFileAtomic, so kill -9 at
// any instant leaves only whole records. It holds two kinds of record, each
// file saying its kind ("kind": "evaluation" | "baseline"):
//   DIR/evaluations/<key>.json            one evaluation of the cost;
//   DIR/evaluations/baseline_<name>.json  the metrics of a reference
//                                         setting (the TC baseline of a
//                                         terrain) the cost is relative to.
// Records written before kinds existed carry none; their file name tells.
// The optimiser asks for points in a deterministic order, so a resumed job
// asks for the same points, finds the finished ones in the store, and
// reaches the same result as an uninterrupted run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace ankletune::tuning {

struct Evaluation {
  std::vector<double> x;                  // physical parameter values
  std::vector<uint64_t> seeds;            // common random numbers used
  double cost = 0.0;
  std::map<std::string, double> metrics;  // e.g. "lambda_s_ml", "mos_ml_left_mm"
  bool ok = true;                         // false: failed, excluded from models
  // Outside the admissible set (the walker fell on a seed): the cost holds
  // the penalty for the record, but no model is fitted through the cliff.
  bool infeasible = false;
  std::string error;                      // why it failed
  // The cost of each rollout seed alone (same order as the seeds it ran),
  // when the cost is computed seed by seed (noise-adaptive seeds pair them).
  std::vector<double> seed_costs;
  int index = -1;                         // order in which the optimiser asked
};

// Computes one evaluation; must be thread-safe and deterministic in (x, seeds).
using CostFunction = std::function<Evaluation(const std::vector<double>& x,
                                              const std::vector<uint64_t>& seeds)>;

std::string EvaluationKey(const std::vector<double>& x, const std::vector<uint64_t>& seeds);

class EvaluationStore {
 public:
  // In-memory only (tests, one-shot runs).
  EvaluationStore() = default;
  // Checkpointed to `dir`/evaluations; loads what is there when `resume`.
  // Throws datasets::InputError if `dir` holds evaluations and !resume, or a
  // record there is corrupt (naming the file).
  EvaluationStore(const std::filesystem::path& dir, bool resume);

  std::optional<Evaluation> Find(const std::vector<double>& x,
                                 const std::vector<uint64_t>& seeds) const;
  void Record(const Evaluation& e);
  // Number of evaluation records (baselines not counted).
  size_t size() const;

  // Baseline records, by name (e.g. "tuning_63"): metrics of a reference
  // setting measured on `seeds`. Find returns nothing when the record is
  // absent or was measured on other seeds.
  std::optional<std::map<std::string, double>> FindBaseline(
      const std::string& name, const std::vector<uint64_t>& seeds) const;
  void RecordBaseline(const std::string& name, const std::vector<uint64_t>& seeds,
                      const std::map<std::string, double>& metrics);
  size_t loaded_from_disk() const { return loaded_; }

 private:
  std::filesystem::path dir_;
  mutable std::mutex mutex_;
  struct BaselineRecord {
    std::vector<uint64_t> seeds;
    std::map<std::string, double> metrics;
  };
  std::map<std::string, Evaluation> records_;
  std::map<std::string, BaselineRecord> baselines_;
  size_t loaded_ = 0;
};

// Evaluates a batch: finished points come from the store, the others run on
// `threads` worker threads, each recorded as soon as it completes. Results
// are returned in the order of `xs`. Exceptions from `cost` become failed
// evaluations carrying the message.
std::vector<Evaluation> EvaluateBatch(const std::vector<std::vector<double>>& xs,
                                      const std::vector<uint64_t>& seeds,
                                      const CostFunction& cost, EvaluationStore* store,
                                      int threads, int* reused = nullptr);

// EvaluateBatch's contract with the work spread some other way (rollout by
// rollout over a pool: rollout_evaluation.h).
using BatchEvaluator = std::function<std::vector<Evaluation>(
    const std::vector<std::vector<double>>& xs, const std::vector<uint64_t>& seeds,
    EvaluationStore* store, int* reused)>;

}  // namespace ankletune::tuning
