#include "tuning/rollout_pool.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

#include "tuning/stop_request.h"

namespace ankletune::tuning {
using nlohmann::json;

RolloutOutcome RunOneRollout(const RolloutFunction& rollout, const RolloutTask& task) {
  RolloutOutcome out;
  try {
    out.metrics = rollout(task.setting, task.terrain, task.seed);
  } catch (const std::exception& e) {
    out.error = e.what();
    if (out.error.empty()) out.error = "rollout failed";
  }
  return out;
}

namespace {

class ThreadPool final : public RolloutPool {
 public:
  ThreadPool(RolloutFunction rollout, int threads)
      : rollout_(std::move(rollout)), threads_(std::max(1, threads)) {}

  void Run(const std::vector<RolloutTask>& tasks, const OutcomeCallback& done) override {
    ThrowIfStopRequested();
    if (threads_ == 1 || tasks.size() <= 1) {
      for (size_t i = 0; i < tasks.size(); ++i) {
        done(i, RunOneRollout(rollout_, tasks[i]));
        ThrowIfStopRequested();
      }
      return;
    }
    std::mutex mutex;
    std::condition_variable ready;
    std::deque<std::pair<size_t, RolloutOutcome>> finished;
    size_t next = 0;
    bool abandon = false;
    auto worker = [&] {
      for (;;) {
        size_t i;
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (abandon || next >= tasks.size()) return;
          i = next++;
        }
        RolloutOutcome o = RunOneRollout(rollout_, tasks[i]);
        std::lock_guard<std::mutex> lock(mutex);
        finished.emplace_back(i, std::move(o));
        ready.notify_one();
      }
    };
    const int n = std::min<int>(threads_, static_cast<int>(tasks.size()));
    std::vector<std::thread> pool;
    for (int t = 0; t < n; ++t) pool.emplace_back(worker);
    auto stop_workers = [&] {
      {
        std::lock_guard<std::mutex> lock(mutex);
        abandon = true;
      }
      for (auto& t : pool) t.join();
    };
    try {
      for (size_t received = 0; received < tasks.size();) {
        std::unique_lock<std::mutex> lock(mutex);
        // A timed wait so a stop request is seen while rollouts run.
        ready.wait_for(lock, std::chrono::milliseconds(100), [&] { return !finished.empty(); });
        while (!finished.empty()) {
          auto item = std::move(finished.front());
          finished.pop_front();
          lock.unlock();
          done(item.first, item.second);
          ++received;
          lock.lock();
        }
        lock.unlock();
        ThrowIfStopRequested();
      }
    } catch (...) {
      stop_workers();
      throw;
    }
    stop_workers();
  }

  int width() const override { return threads_; }
  std::string Describe() const override {
    return std::to_string(threads_) + (threads_ == 1 ? " thread" : " threads");
  }

 private:
  RolloutFunction rollout_;
  int threads_;
};

uint64_t Bits(double v) {
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

double FromBits(uint64_t b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

}  // namespace

std::unique_ptr<RolloutPool> MakeThreadPool(RolloutFunction rollout, int threads) {
  return std::make_unique<ThreadPool>(std::move(rollout), threads);
}

std::string EncodeTask(const RolloutTask& t) {
  json j;
  j["a"] = t.setting.admittance;
  j["s"] = {Bits(t.setting.k_d_nm_per_deg), Bits(t.setting.feedback_gain_k),
            Bits(t.setting.b_d_nms_per_deg), Bits(t.setting.equilibrium_offset_deg)};
  j["t"] = t.terrain;
  j["r"] = t.seed;
  return j.dump();
}

RolloutTask DecodeTask(const std::string& text) {
  const json j = json::parse(text);
  RolloutTask t;
  t.setting.admittance = j.at("a").get<bool>();
  const auto s = j.at("s").get<std::vector<uint64_t>>();
  t.setting.k_d_nm_per_deg = FromBits(s.at(0));
  t.setting.feedback_gain_k = FromBits(s.at(1));
  t.setting.b_d_nms_per_deg = FromBits(s.at(2));
  t.setting.equilibrium_offset_deg = FromBits(s.at(3));
  t.terrain = j.at("t").get<std::string>();
  t.seed = j.at("r").get<uint64_t>();
  return t;
}

std::string EncodeOutcome(const RolloutOutcome& o) {
  json j;
  j["e"] = o.error;
  json m = json::object();
  for (const auto& [k, v] : o.metrics) m[k] = Bits(v);
  j["m"] = m;
  return j.dump();
}

RolloutOutcome DecodeOutcome(const std::string& text) {
  const json j = json::parse(text);
  RolloutOutcome o;
  o.error = j.at("e").get<std::string>();
  for (const auto& [k, v] : j.at("m").items()) o.metrics[k] = FromBits(v.get<uint64_t>());
  return o;
}

}  // namespace ankletune::tuning
