// In-process device on a loopback bus (see simulated_device.h).
#include "deploy/simulated_device.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "controllers/can_parameter_hooks.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;

class SimulatedDevice::Hooks final : public c::CanDeviceHooks {
 public:
  explicit Hooks(const SimulatedDeviceOptions& o) : options_(o) {}
  uint32_t ValidateImage(const uint8_t* image, uint32_t size) override {
    return c::ParameterImageVerdict(image, size);
  }
  bool IsSafeInstant() override { return safe_; }
  void ApplyImage(const uint8_t*, uint32_t) override { ++applications_; }
  void SetTime(int64_t now_us) {
    if (!options_.walking) {
      safe_ = true;
      return;
    }
    const double t = static_cast<double>(now_us) * 1e-6;
    const double phase = std::fmod(t, options_.stride_period_s) / options_.stride_period_s;
    safe_ = phase >= options_.swing_start && phase < options_.swing_end;
  }
  int applications_ = 0;

 private:
  SimulatedDeviceOptions options_;
  bool safe_ = false;
};

SimulatedDevice::SimulatedDevice(const SimulatedDeviceOptions& options,
                                 const c::ParameterBlock& initial)
    : hooks_(std::make_unique<Hooks>(options)) {
  c::CanReceiverConfig config;
  config.node_id = options.node;
  config.schema_id = c::kParameterSchemaVersion;
  config.firmware_version = options.firmware_version;
  config.timeout_ms = options.timeout_ms;
  flash_ = std::make_unique<c::CanSlotMemory>();
  receiver_ = std::make_unique<c::CanReceiver>(config, hooks_.get(), &flash_->flash);
  if (!receiver_->config_ok()) throw std::invalid_argument("simulated device: invalid node/config");
  uint8_t bytes[sizeof(c::ParameterBlock)];
  std::memcpy(bytes, &initial, sizeof bytes);
  if (!receiver_->InstallActive(bytes, sizeof bytes, initial.generation)) {
    throw std::invalid_argument("simulated device: initial parameter block refused");
  }
  bus_ = std::make_unique<LoopbackBus>(receiver_.get(), options.bus);
  Hooks* hooks = hooks_.get();
  bus_->set_on_poll([hooks](int64_t now_us) { hooks->SetTime(now_us); });
}

SimulatedDevice::~SimulatedDevice() = default;

int SimulatedDevice::applications() const { return hooks_->applications_; }

}  // namespace ankletune::deploy
