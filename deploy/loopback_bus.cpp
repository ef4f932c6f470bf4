// Simulated-time CAN bus with a device and fault injection (see loopback_bus.h).
#include "deploy/loopback_bus.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace ankletune::deploy {
namespace {

bool IsProbability(double p) { return p >= 0.0 && p <= 1.0; }

}  // namespace

bool LoopbackFaults::IsValid(std::string* error) const {
  const double ps[] = {drop, duplicate, corrupt, reorder, delay, device_reset};
  for (double p : ps) {
    if (!IsProbability(p)) {
      if (error) *error = "fault probability " + std::to_string(p) + " outside [0, 1]";
      return false;
    }
  }
  if (reorder_us < 0 || delay_us < 0) {
    if (error) *error = "fault delays must be >= 0 us";
    return false;
  }
  return true;
}

bool LoopbackOptions::IsValid(std::string* error) const {
  if (timing.nominal_bit_rate <= 0 || timing.data_bit_rate < 0) {
    if (error) *error = "bit rate must be > 0 bit/s";
    return false;
  }
  if (device_latency_us < 0 || poll_period_us <= 0) {
    if (error) *error = "device latency must be >= 0 us and poll period > 0 us";
    return false;
  }
  return faults.IsValid(error);
}

LoopbackBus::LoopbackBus(controllers::CanReceiver* device, const LoopbackOptions& options)
    : device_(device), options_(options), rng_(options.seed) {
  std::string error;
  if (device_ == nullptr) throw std::invalid_argument("loopback bus: no device");
  if (!options_.IsValid(&error)) throw std::invalid_argument("loopback bus: " + error);
  next_poll_ns_ = options_.poll_period_us * 1000;
}

bool LoopbackBus::Chance(double p) { return p > 0.0 && uniform_(rng_) < p; }

void LoopbackBus::DrainDevice() {
  CanFrame f;
  while (device_->PopTx(&f)) {
    pending_.push_back({f, now_ns_ + options_.device_latency_us * 1000, true, true});
  }
}

void LoopbackBus::Deliver(const Delivery& d) {
  if (!d.to_device) {
    host_rx_.push_back(d.frame);
    return;
  }
  if (Chance(options_.faults.device_reset)) {
    device_->Reset();
    ++stats_.device_resets;
  }
  device_->HandleFrame(d.frame, static_cast<uint32_t>(now_ns_ / 1'000'000));
  DrainDevice();
}

void LoopbackBus::Transmit(size_t index, int64_t start_ns) {
  Pending p = pending_[index];
  pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(index));
  const int64_t end_ns = start_ns + FrameDurationNs(p.frame, options_.timing);
  bus_free_ns_ = end_ns;
  stats_.busy_ns += end_ns - start_ns;
  ++stats_.frames_on_bus;
  if (p.from_device) {
    ++stats_.device_frames;
  } else {
    ++stats_.host_frames;
  }
  if (!p.from_device && p.faults_allowed) ++host_sent_;
  const LoopbackFaults& f = options_.faults;
  int64_t at_ns = end_ns;
  if (p.faults_allowed) {
    if (Chance(f.drop)) {
      ++stats_.dropped;
      return;
    }
    if (p.frame.len > 0 && Chance(f.corrupt)) {
      std::uniform_int_distribution<int> bit(0, p.frame.len * 8 - 1);
      const int b = bit(rng_);
      p.frame.data[b / 8] = static_cast<uint8_t>(p.frame.data[b / 8] ^ (1u << (b % 8)));
      ++stats_.corrupted;
    }
    if (Chance(f.delay)) {
      at_ns += f.delay_us * 1000;
      ++stats_.delayed;
    } else if (Chance(f.reorder)) {
      at_ns += f.reorder_us * 1000;
      ++stats_.reordered;
    }
    if (Chance(f.duplicate)) {
      pending_.push_back({p.frame, end_ns, p.from_device, false});
      ++stats_.duplicated;
    }
  }
  in_flight_.emplace(at_ns, Delivery{p.frame, !p.from_device});
}

bool LoopbackBus::StepUntil(int64_t limit_ns) {
  constexpr int64_t kNever = std::numeric_limits<int64_t>::max();
  int64_t tx_ns = kNever;
  if (!pending_.empty()) {
    int64_t earliest = kNever;
    for (const Pending& p : pending_) earliest = std::min(earliest, p.ready_ns);
    tx_ns = std::max({bus_free_ns_, earliest, now_ns_});
  }
  const int64_t delivery_ns = in_flight_.empty() ? kNever : in_flight_.begin()->first;
  const int64_t next = std::min({tx_ns, delivery_ns, next_poll_ns_});
  if (next > limit_ns) {
    now_ns_ = std::max(now_ns_, limit_ns);
    return false;
  }
  now_ns_ = std::max(now_ns_, next);
  if (delivery_ns == next) {
    const Delivery d = in_flight_.begin()->second;
    in_flight_.erase(in_flight_.begin());
    Deliver(d);
  } else if (next_poll_ns_ == next) {
    next_poll_ns_ += options_.poll_period_us * 1000;
    if (on_poll_) on_poll_(now_ns_ / 1000);
    device_->Poll(static_cast<uint32_t>(now_ns_ / 1'000'000));
    DrainDevice();
  } else {
    // Arbitration among the frames ready now: the lowest identifier wins.
    size_t winner = pending_.size();
    for (size_t i = 0; i < pending_.size(); ++i) {
      if (pending_[i].ready_ns > tx_ns) continue;
      if (winner == pending_.size() || pending_[i].frame.id < pending_[winner].frame.id) {
        winner = i;
      }
    }
    Transmit(winner, tx_ns);
  }
  return true;
}

void LoopbackBus::Send(const CanFrame& frame) {
  const bool fd = (frame.flags & controllers::kCanFlagFd) != 0;
  if (!controllers::IsValidCanLength(frame.len, fd)) {
    throw TransportError("loopback: invalid frame length " + std::to_string(frame.len));
  }
  pending_.push_back({frame, now_ns_, false, true});
  const uint64_t target = host_sent_ + 1;
  while (host_sent_ < target) StepUntil(std::numeric_limits<int64_t>::max());
  // The host's write completes when its frame has left the bus.
  const int64_t end_ns = bus_free_ns_;
  while (StepUntil(end_ns)) {
  }
}

std::optional<CanFrame> LoopbackBus::Receive(int64_t timeout_us) {
  const int64_t deadline = now_ns_ + std::max<int64_t>(timeout_us, 0) * 1000;
  for (;;) {
    if (!host_rx_.empty()) {
      CanFrame f = host_rx_.front();
      host_rx_.pop_front();
      return f;
    }
    if (!StepUntil(deadline)) return std::nullopt;
  }
}

}  // namespace ankletune::deploy
