#include "tuning/mpi_pool.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tuning/stop_request.h"

#ifdef ANKLETUNE_HAVE_MPI
#include <mpi.h>
#endif

namespace ankletune::tuning {

bool LaunchedByMpiLauncher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(v) != nullptr) return true;
  }
  return false;
}

#ifndef ANKLETUNE_HAVE_MPI

std::string MpiDescription() { return "without MPI"; }
MpiSession::MpiSession(bool /*activate*/) {}
MpiSession::~MpiSession() = default;
void MpiSession::StopWorkers() {}
std::unique_ptr<RolloutPool> MakeMpiPool() {
  throw std::runtime_error("this ankletune was built without MPI (see ankletune --version)");
}
void ServeRollouts(const RolloutFunction& /*rollout*/) {
  throw std::runtime_error("this ankletune was built without MPI (see ankletune --version)");
}

#else

namespace {

enum Tag : int { kTask = 1, kResult = 2, kStop = 3 };

// Sleeps a little longer each call, up to `cap`; Reset() after work.
class Backoff {
 public:
  explicit Backoff(std::chrono::microseconds cap) : cap_(cap) {}
  void Wait() {
    std::this_thread::sleep_for(delay_);
    delay_ = std::min(cap_, delay_ * 2);
  }
  void Reset() { delay_ = std::chrono::microseconds(20); }

 private:
  std::chrono::microseconds cap_;
  std::chrono::microseconds delay_{20};
};

void Send(const std::string& text, int dest, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

std::string Receive(const MPI_Status& probed) {
  int count = 0;
  MPI_Get_count(&probed, MPI_CHAR, &count);
  std::string text(static_cast<size_t>(count), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return text;
}

class MpiPool final : public RolloutPool {
 public:
  MpiPool() {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    workers_ = size - 1;
    if (workers_ < 1) throw std::runtime_error("MPI pool: needs at least 2 ranks");
    load_.assign(static_cast<size_t>(size), 0);
  }

  void Run(const std::vector<RolloutTask>& tasks, const OutcomeCallback& done) override {
    ThrowIfStopRequested();
    std::deque<size_t> queue;
    for (size_t i = 0; i < tasks.size(); ++i) queue.push_back(i);
    std::map<uint64_t, size_t> in_flight;   // task id -> index in `tasks`
    // Every worker gets a first task, then a second one queued behind it,
    // so it never waits for rank 0 between two tasks; no worker holds more
    // than kDepth.
    auto dispatch = [&] {
      for (int level = 1; level <= kDepth; ++level) {
        for (int w = 1; w <= workers_ && !queue.empty(); ++w) {
          if (load_[w] >= level) continue;
          const uint64_t id = next_id_++;
          in_flight[id] = queue.front();
          ++load_[w];
          Send(std::to_string(id) + " " + EncodeTask(tasks[queue.front()]), w, kTask);
          queue.pop_front();
        }
      }
    };
    dispatch();
    Backoff backoff(std::chrono::microseconds(500));
    size_t received = 0;
    while (received < tasks.size()) {
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, kResult, MPI_COMM_WORLD, &flag, &status);
      if (!flag) {
        ThrowIfStopRequested();
        backoff.Wait();
        continue;
      }
      backoff.Reset();
      const std::string text = Receive(status);
      const size_t space = text.find(' ');
      const uint64_t id = std::stoull(text.substr(0, space));
      --load_[status.MPI_SOURCE];
      const auto it = in_flight.find(id);
      if (it == in_flight.end()) {   // a task of an earlier, stopped Run
        dispatch();
        continue;
      }
      const size_t index = it->second;
      in_flight.erase(it);
      dispatch();   // keep the worker fed before the caller's bookkeeping
      done(index, DecodeOutcome(text.substr(space + 1)));
      ++received;
    }
  }

  int width() const override { return workers_; }
  std::string Describe() const override {
    return std::to_string(workers_) + (workers_ == 1 ? " MPI worker rank" : " MPI worker ranks");
  }

 private:
  static constexpr int kDepth = 2;
  int workers_ = 0;
  uint64_t next_id_ = 0;
  std::vector<int> load_;   // tasks sent to each worker and not answered
};

}  // namespace

std::string MpiDescription() {
  char version[MPI_MAX_LIBRARY_VERSION_STRING];
  int length = 0;
  MPI_Get_library_version(version, &length);
  std::string s(version, static_cast<size_t>(length));
  const size_t cut = s.find_first_of(",\n");
  return "MPI: " + (cut == std::string::npos ? s : s.substr(0, cut));
}

MpiSession::MpiSession(bool activate) {
  if (!activate) return;
  // Rank 0 runs one search thread per terrain (shared_pool.h); only the
  // main thread calls MPI.
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (!active_) return;
  StopWorkers();
  MPI_Finalize();
}

void MpiSession::StopWorkers() {
  if (!active_ || rank_ != 0 || workers_stopped_) return;
  workers_stopped_ = true;
  for (int w = 1; w < size_; ++w) Send("", w, kStop);
}

std::unique_ptr<RolloutPool> MakeMpiPool() { return std::make_unique<MpiPool>(); }

void ServeRollouts(const RolloutFunction& rollout) {
  Backoff backoff(std::chrono::milliseconds(1));
  for (;;) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      backoff.Wait();
      continue;
    }
    backoff.Reset();
    const std::string text = Receive(status);
    if (status.MPI_TAG == kStop) return;
    const size_t space = text.find(' ');
    const RolloutOutcome outcome = RunOneRollout(rollout, DecodeTask(text.substr(space + 1)));
    Send(text.substr(0, space) + " " + EncodeOutcome(outcome), 0, kResult);
  }
}

#endif

}  // namespace ankletune::tuning
