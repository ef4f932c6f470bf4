// How the host side of the parameter protocol (deploy/can_host.h) reaches a
// bus: SocketCAN (socketcan_transport.h), the in-process loopback with a
// simulated device (loopback_bus.h), or a candump log replay
// (candump_log.h). Time is the transport's: wall clock on a real bus,
// simulated bus time on the loopback, so timeouts mean the same on both.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "controllers/can_frame.h"

namespace ankletune::deploy {

using controllers::CanFrame;

// The bus itself failed (no such interface, bus-off, socket error, replay
// diverged): not retried by the protocol.
class TransportError : public std::runtime_error {
 public:
  explicit TransportError(const std::string& message) : std::runtime_error(message) {}
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  // Queues one frame for transmission; throws TransportError.
  virtual void Send(const CanFrame& frame) = 0;
  // The next received frame, or nullopt once timeout_us has passed.
  virtual std::optional<CanFrame> Receive(int64_t timeout_us) = 0;
  // Microseconds on the transport's clock.
  virtual int64_t NowUs() = 0;
};

}  // namespace ankletune::deploy
