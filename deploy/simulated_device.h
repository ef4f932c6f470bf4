// A whole device in-process: the controllers/ CanReceiver with the real
// parameter-block validator behind a LoopbackBus, safe instants following a
// walking gait (swing phase of each stride) or standstill. Used by
// `ankletune push --iface sim`, the push benchmark and tests.
#pragma once

#include <cstdint>
#include <memory>

#include "controllers/can_receiver.h"
#include "controllers/parameter_block.h"
#include "deploy/loopback_bus.h"

namespace ankletune::deploy {

struct SimulatedDeviceOptions {
  uint8_t node = 1;
  uint32_t firmware_version = 0x00010000;
  uint32_t timeout_ms = 500;
  bool walking = true;            // false: always at standstill (always safe)
  double stride_period_s = 1.2;
  double swing_start = 0.62;      // gait fraction of swing start/end
  double swing_end = 0.95;
  LoopbackOptions bus;
};

class SimulatedDevice {
 public:
  // Starts with `initial` active (it must pass the validator).
  SimulatedDevice(const SimulatedDeviceOptions& options, const controllers::ParameterBlock& initial);
  ~SimulatedDevice();
  SimulatedDevice(const SimulatedDevice&) = delete;
  SimulatedDevice& operator=(const SimulatedDevice&) = delete;

  LoopbackBus& bus() { return *bus_; }
  controllers::CanReceiver& receiver() { return *receiver_; }
  int applications() const;

 private:
  class Hooks;
  std::unique_ptr<Hooks> hooks_;
  std::unique_ptr<controllers::CanSlotMemory> flash_;
  std::unique_ptr<controllers::CanReceiver> receiver_;
  std::unique_ptr<LoopbackBus> bus_;
};

}  // namespace ankletune::deploy
