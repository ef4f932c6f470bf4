#include "tuning/shared_pool.h"

#include <condition_variable>
#include <algorithm>
#include <deque>
#include <limits>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "tuning/stop_request.h"

namespace ankletune::tuning {
namespace {

struct Shared {
  std::mutex mutex;
  std::condition_variable to_driver, to_clients;
  bool aborted = false;
};

struct Slot {
  const std::vector<RolloutTask>* tasks = nullptr;   // a submitted batch not yet taken
  size_t taken = 0;                                  // of it, so far (background)
  bool background = false;
  bool submitted = false;                            // ever (a background client's first batch)
  std::deque<std::pair<size_t, RolloutOutcome>> outcomes;
  bool finished = false;
  std::exception_ptr error;
};

class ClientPool final : public RolloutPool {
 public:
  ClientPool(Shared& shared, Slot& slot, const RolloutPool& base)
      : shared_(shared), slot_(slot), base_(base) {}

  void Run(const std::vector<RolloutTask>& tasks, const OutcomeCallback& done) override {
    ThrowIfStopRequested();
    if (tasks.empty()) return;
    std::unique_lock<std::mutex> lock(shared_.mutex);
    slot_.tasks = &tasks;
    slot_.taken = 0;
    slot_.submitted = true;
    shared_.to_driver.notify_one();
    for (size_t received = 0; received < tasks.size();) {
      shared_.to_clients.wait(lock, [&] { return shared_.aborted || !slot_.outcomes.empty(); });
      if (shared_.aborted) {
        slot_.tasks = nullptr;
        throw std::runtime_error("run abandoned: another run on the shared pool stopped");
      }
      while (!slot_.outcomes.empty()) {
        auto item = std::move(slot_.outcomes.front());
        slot_.outcomes.pop_front();
        lock.unlock();
        done(item.first, item.second);
        ++received;
        lock.lock();
      }
    }
  }
  int width() const override { return base_.width(); }
  std::string Describe() const override { return base_.Describe(); }

 private:
  Shared& shared_;
  Slot& slot_;
  const RolloutPool& base_;
};

}  // namespace

void RunOnSharedPool(RolloutPool& pool, const std::vector<std::function<void(RolloutPool&)>>& foreground,
                     const std::vector<std::function<void(RolloutPool&)>>& background) {
  if (foreground.size() == 1 && background.empty()) {
    foreground[0](pool);
    return;
  }
  std::vector<std::function<void(RolloutPool&)>> clients = foreground;
  clients.insert(clients.end(), background.begin(), background.end());
  Shared shared;
  std::vector<Slot> slots(clients.size());
  for (size_t c = foreground.size(); c < slots.size(); ++c) slots[c].background = true;
  std::vector<std::unique_ptr<ClientPool>> proxies;
  for (auto& s : slots) proxies.push_back(std::make_unique<ClientPool>(shared, s, pool));
  std::vector<std::thread> threads;
  for (size_t c = 0; c < clients.size(); ++c) {
    threads.emplace_back([&, c] {
      std::exception_ptr error;
      try {
        clients[c](*proxies[c]);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(shared.mutex);
      slots[c].finished = true;
      slots[c].error = error;
      shared.to_driver.notify_one();
    });
  }
  std::exception_ptr failure;
  auto abort_all = [&] {
    std::lock_guard<std::mutex> lock(shared.mutex);
    shared.aborted = true;
    shared.to_clients.notify_all();
  };
  for (;;) {
    std::vector<RolloutTask> merged;
    std::vector<std::pair<size_t, size_t>> origin;   // merged task -> (client, its index)
    {
      std::unique_lock<std::mutex> lock(shared.mutex);
      // Every running foreground client has submitted (only background
      // ones left: every one of those), or some client failed.
      shared.to_driver.wait(lock, [&] {
        bool foreground_running = false;
        for (const Slot& s : slots) {
          if (s.error) return true;
          if (!s.finished && !s.background) {
            foreground_running = true;
            if (s.tasks == nullptr) return false;
          }
          // A background client's first batch is waited for, so the first
          // merge does not depend on thread start-up order.
          if (!s.finished && s.background && !s.submitted) return false;
        }
        if (foreground_running) return true;
        for (const Slot& s : slots) {
          if (!s.finished && s.tasks == nullptr) return false;
        }
        return true;
      });
      bool all_finished = true;
      for (const Slot& s : slots) {
        if (s.error && !failure) failure = s.error;
        all_finished = all_finished && s.finished;
      }
      if (failure || all_finished) break;
      for (size_t c = 0; c < slots.size(); ++c) {
        if (slots[c].background || slots[c].finished || slots[c].tasks == nullptr) continue;
        const std::vector<RolloutTask>& t = *slots[c].tasks;
        for (size_t i = 0; i < t.size(); ++i) {
          merged.push_back(t[i]);
          origin.emplace_back(c, i);
        }
        slots[c].tasks = nullptr;
      }
      // Background tasks fill the merged run up to a multiple of the width
      // (all of them when no search is waiting).
      const size_t width = static_cast<size_t>(std::max(1, pool.width()));
      size_t room = merged.empty() ? std::numeric_limits<size_t>::max()
                                   : (width - merged.size() % width) % width;
      for (size_t c = 0; c < slots.size() && room > 0; ++c) {
        Slot& s = slots[c];
        if (!s.background || s.finished || s.tasks == nullptr) continue;
        const std::vector<RolloutTask>& t = *s.tasks;
        for (; s.taken < t.size() && room > 0; ++s.taken, --room) {
          merged.push_back(t[s.taken]);
          origin.emplace_back(c, s.taken);
        }
        if (s.taken == t.size()) s.tasks = nullptr;
      }
    }
    try {
      pool.Run(merged, [&](size_t k, const RolloutOutcome& o) {
        std::lock_guard<std::mutex> lock(shared.mutex);
        slots[origin[k].first].outcomes.emplace_back(origin[k].second, o);
        shared.to_clients.notify_all();
      });
    } catch (...) {
      failure = std::current_exception();
      break;
    }
  }
  if (failure) abort_all();
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace ankletune::tuning
