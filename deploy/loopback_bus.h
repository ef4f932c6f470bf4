// An in-process CAN bus joining the host (this object is its CanTransport)
// and a device-side controllers::CanReceiver, on simulated time, with fault
// injection. What the acceptance tests and the push benchmark run.
//
// Timing: one shared bus. A frame waits until the bus is free, then occupies
// it for FrameDurationNs() (exact stuffed bit count, can_bit_timing.h); when
// two frames are ready the lower identifier wins arbitration (device
// responses 0x580+N beat host segments 0x680+N, as on a real bus). The
// device answers device_latency_us after a frame has been delivered, and its
// Poll() runs every poll_period_us (the firmware's control loop). Host Send()
// returns when its frame has left the bus; Receive() advances time until a
// device frame arrives or the timeout passes. Nothing is wall-clock.
//
// Faults (independent per transmitted frame, both directions, from a fixed
// seed): drop (the receiver never sees it), duplicate (sent twice),
// corrupt (one data bit flipped and still delivered, i.e. an error the
// bus CRC-15 would normally catch: the protocol's CRC-32 must), reorder
// (delivered after the next few frames), delay (delivered delay_us late),
// device_reset (the device power-cycles just before handling a frame);
// and one outage: from a simulated instant (or from the moment the first
// COMMIT has reached the device) for a while (or for ever) the bus carries
// nothing, in either direction.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "controllers/can_receiver.h"
#include "deploy/can_bit_timing.h"
#include "deploy/can_transport.h"

namespace ankletune::deploy {

struct LoopbackFaults {
  double drop = 0.0;
  double duplicate = 0.0;
  double corrupt = 0.0;
  double reorder = 0.0;
  double delay = 0.0;
  double device_reset = 0.0;  // per frame delivered to the device
  int64_t reorder_us = 400;   // late by this much (a few frame times)
  int64_t delay_us = 5000;
  // Outage: none when outage_duration_us == 0; kForever never ends.
  static constexpr int64_t kForever = -1;
  int64_t outage_start_us = 0;
  bool outage_after_commit = false;  // start when the first COMMIT has arrived
  int64_t outage_duration_us = 0;

  bool IsValid(std::string* error) const;
};

// Loopback faults and seed as the command line gives them (`push --iface
// sim --faults ...`): comma-separated key=value pairs,
//   drop, duplicate, corrupt, reorder, delay, reset   probabilities in [0, 1]
//   seed                                              integer >= 0
//   outage=START+DURATION  START in ms of simulated time or "commit",
//                          DURATION in ms or "forever"
// e.g. "drop=0.1,corrupt=0.01,seed=7" or "outage=commit+forever".
// Throws datasets::InputError naming the pair, the value and what is allowed.
struct FaultSpec {
  LoopbackFaults faults;
  uint64_t seed = 1;
};
FaultSpec ParseFaultSpec(const std::string& text);

struct LoopbackOptions {
  CanBitTiming timing;
  int64_t device_latency_us = 20;
  int64_t poll_period_us = 1000;
  uint64_t seed = 1;
  LoopbackFaults faults;

  bool IsValid(std::string* error) const;
};

struct LoopbackStats {
  uint64_t frames_on_bus = 0;
  uint64_t host_frames = 0;
  uint64_t device_frames = 0;
  uint64_t dropped = 0;
  uint64_t duplicated = 0;
  uint64_t corrupted = 0;
  uint64_t reordered = 0;
  uint64_t delayed = 0;
  uint64_t device_resets = 0;
  uint64_t lost_in_outage = 0;
  int64_t busy_ns = 0;  // time the bus carried a frame
};

class LoopbackBus final : public CanTransport {
 public:
  // `device` must outlive the bus. Throws std::invalid_argument on bad options.
  LoopbackBus(controllers::CanReceiver* device, const LoopbackOptions& options);

  void Send(const CanFrame& frame) override;
  std::optional<CanFrame> Receive(int64_t timeout_us) override;
  int64_t NowUs() override { return now_ns_ / 1000; }

  // Called at every device poll (before CanReceiver::Poll) with the
  // simulated time; a test uses it to step the controller / gait phase.
  void set_on_poll(std::function<void(int64_t now_us)> on_poll) { on_poll_ = std::move(on_poll); }
  // Changes fault rates mid-run (e.g. a clean read-back).
  void set_faults(const LoopbackFaults& faults) { options_.faults = faults; }
  const LoopbackStats& stats() const { return stats_; }
  int64_t now_ns() const { return now_ns_; }

 private:
  struct Pending {
    CanFrame frame;
    int64_t ready_ns;
    bool from_device;
    bool faults_allowed;
  };
  struct Delivery {
    CanFrame frame;
    bool to_device;
  };

  // Processes the next event if it happens at or before limit_ns; returns
  // false (and sets now to limit_ns) if nothing does.
  bool StepUntil(int64_t limit_ns);
  void Transmit(size_t pending_index, int64_t start_ns);
  void Deliver(const Delivery& d);
  void DrainDevice();
  bool Chance(double p);
  bool InOutage(int64_t at_ns) const;

  controllers::CanReceiver* device_;
  LoopbackOptions options_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  int64_t now_ns_ = 0;
  int64_t bus_free_ns_ = 0;
  int64_t next_poll_ns_ = 0;
  std::vector<Pending> pending_;
  std::multimap<int64_t, Delivery> in_flight_;  // by delivery time
  std::deque<CanFrame> host_rx_;
  uint64_t host_sent_ = 0;  // host frames that have left the bus
  int64_t outage_start_ns_ = -1;  // once known
  std::function<void(int64_t)> on_poll_;
  LoopbackStats stats_;
};

}  // namespace ankletune::deploy
