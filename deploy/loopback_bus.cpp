// Simulated-time CAN bus with a device and fault injection (see loopback_bus.h).
#include "deploy/loopback_bus.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "controllers/can_protocol.h"
#include "datasets/input_error.h"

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
  if (outage_start_us < 0 || (outage_duration_us < 0 && outage_duration_us != kForever)) {
    if (error) *error = "outage start must be >= 0 us and its duration >= 0 us or for ever";
    return false;
  }
  return true;
}

FaultSpec ParseFaultSpec(const std::string& text) {
  FaultSpec spec;
  const std::string allowed =
      "drop, duplicate, corrupt, reorder, delay, reset (probabilities in [0, 1]), seed "
      "(integer >= 0), outage=START+DURATION (START ms or 'commit', DURATION ms or 'forever')";
  auto fail = [&](const std::string& pair, const std::string& why) -> void {
    throw datasets::InputError("--faults '" + text + "': '" + pair + "': " + why +
                               "; expected comma-separated key=value pairs: " + allowed);
  };
  auto number = [&](const std::string& pair, const std::string& v, double lo, double hi) {
    char* end = nullptr;
    errno = 0;
    const double d = std::strtod(v.c_str(), &end);
    if (v.empty() || end != v.c_str() + v.size() || errno != 0 || !(d >= lo && d <= hi)) {
      fail(pair, "'" + v + "' is not a number in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
    }
    return d;
  };
  if (text.empty()) fail("", "empty");
  size_t at = 0;
  while (at <= text.size()) {
    const size_t comma = std::min(text.find(',', at), text.size());
    const std::string pair = text.substr(at, comma - at);
    at = comma + 1;
    const size_t eq = pair.find('=');
    if (eq == std::string::npos) fail(pair, "no '='");
    const std::string key = pair.substr(0, eq);
    const std::string value = pair.substr(eq + 1);
    LoopbackFaults& f = spec.faults;
    if (key == "drop") {
      f.drop = number(pair, value, 0, 1);
    } else if (key == "duplicate") {
      f.duplicate = number(pair, value, 0, 1);
    } else if (key == "corrupt") {
      f.corrupt = number(pair, value, 0, 1);
    } else if (key == "reorder") {
      f.reorder = number(pair, value, 0, 1);
    } else if (key == "delay") {
      f.delay = number(pair, value, 0, 1);
    } else if (key == "reset") {
      f.device_reset = number(pair, value, 0, 1);
    } else if (key == "seed") {
      const double d = number(pair, value, 0, 9007199254740992.0);
      if (d != static_cast<double>(static_cast<uint64_t>(d))) fail(pair, "not an integer");
      spec.seed = static_cast<uint64_t>(d);
    } else if (key == "outage") {
      const size_t plus = value.find('+');
      if (plus == std::string::npos) fail(pair, "expected START+DURATION");
      const std::string start = value.substr(0, plus);
      const std::string duration = value.substr(plus + 1);
      if (start == "commit") {
        f.outage_after_commit = true;
      } else {
        f.outage_start_us = static_cast<int64_t>(number(pair, start, 0, 1e9) * 1000.0);
      }
      f.outage_duration_us = duration == "forever"
                                 ? LoopbackFaults::kForever
                                 : static_cast<int64_t>(number(pair, duration, 0, 1e9) * 1000.0);
    } else {
      fail(pair, "unknown key '" + key + "'");
    }
  }
  return spec;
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

bool LoopbackBus::InOutage(int64_t at_ns) const {
  const LoopbackFaults& f = options_.faults;
  if (f.outage_duration_us == 0) return false;
  const int64_t start_ns = f.outage_after_commit ? outage_start_ns_ : f.outage_start_us * 1000;
  if (start_ns < 0 || at_ns < start_ns) return false;
  return f.outage_duration_us == LoopbackFaults::kForever ||
         at_ns < start_ns + f.outage_duration_us * 1000;
}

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
  const bool command = d.frame.id > controllers::kCanCommandIdBase &&
                       d.frame.id <= controllers::kCanCommandIdBase + controllers::kCanMaxNode;
  if (options_.faults.outage_after_commit && outage_start_ns_ < 0 && command && d.frame.len > 0 &&
      d.frame.data[0] == static_cast<uint8_t>(controllers::CanCommand::kCommit)) {
    outage_start_ns_ = now_ns_;
  }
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
  if (InOutage(start_ns)) {
    ++stats_.lost_in_outage;
    return;
  }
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
