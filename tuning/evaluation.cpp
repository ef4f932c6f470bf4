#include "tuning/evaluation.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cinttypes>
#include <cstdio>
#include <exception>
#include <thread>

#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"
#include "datasets/input_error.h"

namespace ankletune::tuning {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kEvaluationKind = "evaluation";
constexpr const char* kBaselineKind = "baseline";
constexpr const char* kBaselinePrefix = "baseline_";

json ToJson(const Evaluation& e) {
  json j;
  j["kind"] = kEvaluationKind;
  j["x"] = e.x;
  j["seeds"] = e.seeds;
  j["cost"] = e.ok ? json(e.cost) : json(nullptr);
  j["metrics"] = e.metrics;
  j["ok"] = e.ok;
  j["infeasible"] = e.infeasible;
  j["error"] = e.error;
  j["index"] = e.index;
  if (!e.seed_costs.empty()) j["seed_costs"] = e.seed_costs;
  return j;
}

Evaluation FromJson(const json& j) {
  Evaluation e;
  e.x = j.at("x").get<std::vector<double>>();
  e.seeds = j.at("seeds").get<std::vector<uint64_t>>();
  e.ok = j.at("ok").get<bool>();
  e.cost = e.ok ? j.at("cost").get<double>() : 0.0;
  e.metrics = j.at("metrics").get<std::map<std::string, double>>();
  e.infeasible = j.value("infeasible", false);  // absent in records of earlier versions
  e.error = j.at("error").get<std::string>();
  e.index = j.at("index").get<int>();
  if (j.contains("seed_costs")) e.seed_costs = j.at("seed_costs").get<std::vector<double>>();
  return e;
}

// The kind a record file states; records of earlier versions state none
// and are told apart by their file name.
std::string RecordKind(const json& j, const fs::path& file) {
  if (j.contains("kind")) return j.at("kind").get<std::string>();
  return file.filename().string().rfind(kBaselinePrefix, 0) == 0 ? kBaselineKind
                                                                 : kEvaluationKind;
}

}  // namespace

std::string EvaluationKey(const std::vector<double>& x, const std::vector<uint64_t>& seeds) {
  std::string text;
  char buf[64];
  for (double v : x) {
    std::snprintf(buf, sizeof buf, "%.17g,", v);
    text += buf;
  }
  text += "|";
  for (uint64_t s : seeds) text += std::to_string(s) + ",";
  std::snprintf(buf, sizeof buf, "%016" PRIx64, datasets::Fnv1a64(text));
  return buf;
}

EvaluationStore::EvaluationStore(const fs::path& dir, bool resume) : dir_(dir / "evaluations") {
  std::error_code ec;
  if (fs::exists(dir_)) {
    bool any = false;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      if (entry.path().extension() != ".json") continue;  // temp files of a killed write
      any = true;
      if (!resume) break;
      const std::string text = datasets::ReadFile(entry.path());
      std::string kind = "checkpoint";
      try {
        const json j = json::parse(text);
        kind = RecordKind(j, entry.path());
        if (kind == kEvaluationKind) {
          Evaluation e = FromJson(j);
          records_[EvaluationKey(e.x, e.seeds)] = std::move(e);
          ++loaded_;
        } else if (kind == kBaselineKind) {
          const std::string stem = entry.path().stem().string();
          const std::string name = stem.rfind(kBaselinePrefix, 0) == 0
                                       ? stem.substr(std::string(kBaselinePrefix).size())
                                       : stem;
          baselines_[name] = {j.at("seeds").get<std::vector<uint64_t>>(),
                              j.at("metrics").get<std::map<std::string, double>>()};
        } else {
          kind = "checkpoint";
          throw std::runtime_error("unknown record kind '" + j.at("kind").get<std::string>() +
                                   "' (expected evaluation or baseline)");
        }
      } catch (const std::exception& ex) {
        throw datasets::InputError(entry.path().string() + ": corrupt " + kind + " record (" +
                                   ex.what() + "); delete it to re-run that " +
                                   (kind == "checkpoint" ? std::string("step") : kind));
      }
    }
    if (any && !resume) {
      throw datasets::InputError(dir.string() +
                                 ": holds evaluations of a previous job; pass --resume to "
                                 "continue it or choose a new --out directory");
    }
  }
  fs::create_directories(dir_, ec);
  if (ec) throw datasets::InputError(dir_.string() + ": cannot create: " + ec.message());
}

std::optional<Evaluation> EvaluationStore::Find(const std::vector<double>& x,
                                                const std::vector<uint64_t>& seeds) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = records_.find(EvaluationKey(x, seeds));
  if (it == records_.end()) return std::nullopt;
  return it->second;
}

void EvaluationStore::Record(const Evaluation& e) {
  const std::string key = EvaluationKey(e.x, e.seeds);
  if (!dir_.empty()) datasets::WriteFileAtomic(dir_ / (key + ".json"), ToJson(e).dump(1));
  std::lock_guard<std::mutex> lock(mutex_);
  records_[key] = e;
}

std::optional<std::map<std::string, double>> EvaluationStore::FindBaseline(
    const std::string& name, const std::vector<uint64_t>& seeds) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = baselines_.find(name);
  if (it == baselines_.end() || it->second.seeds != seeds) return std::nullopt;
  return it->second.metrics;
}

void EvaluationStore::RecordBaseline(const std::string& name, const std::vector<uint64_t>& seeds,
                                     const std::map<std::string, double>& metrics) {
  if (!dir_.empty()) {
    json j;
    j["kind"] = kBaselineKind;
    j["name"] = name;
    j["seeds"] = seeds;
    j["metrics"] = metrics;
    datasets::WriteFileAtomic(dir_ / (kBaselinePrefix + name + ".json"), j.dump(1));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  baselines_[name] = {seeds, metrics};
}

size_t EvaluationStore::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return records_.size();
}

std::vector<Evaluation> EvaluateBatch(const std::vector<std::vector<double>>& xs,
                                      const std::vector<uint64_t>& seeds,
                                      const CostFunction& cost, EvaluationStore* store,
                                      int threads, int* reused) {
  std::vector<Evaluation> out(xs.size());
  std::vector<size_t> todo;
  int n_reused = 0;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (store != nullptr) {
      if (auto found = store->Find(xs[i], seeds)) {
        out[i] = *found;
        ++n_reused;
        continue;
      }
    }
    todo.push_back(i);
  }
  if (reused != nullptr) *reused = n_reused;

  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t k = next++; k < todo.size(); k = next++) {
      const size_t i = todo[k];
      Evaluation e;
      try {
        e = cost(xs[i], seeds);
      } catch (const std::exception& ex) {
        e.ok = false;
        e.error = ex.what();
      }
      e.x = xs[i];
      e.seeds = seeds;
      if (e.ok && !std::isfinite(e.cost)) {
        e.ok = false;
        e.error = "cost is not finite";
      }
      if (store != nullptr) store->Record(e);
      out[i] = std::move(e);
    }
  };
  const int n_threads = std::max(1, std::min<int>(threads, static_cast<int>(todo.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n_threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return out;
}

}  // namespace ankletune::tuning
