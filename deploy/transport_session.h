// Opens the bus a push or rollback talks over, from command-line words:
//   iface "sim"      an in-process simulated device (SimulatedDevice, with
//                    the default parameter block active) on simulated time
//   iface <name>     SocketCAN interface, e.g. can0 or vcan0
//   replay <file>    a recorded candump log instead of a bus
// and, with log <file>, records every frame to a candump log that Finish()
// writes (atomically) when the session ends, also after a failure. Whether
// that log can be written is checked when the session opens, before a frame
// is sent; faults (ParseFaultSpec text) go to the simulated device's bus.
#pragma once

#include <memory>
#include <string>

#include "deploy/can_transport.h"
#include "deploy/candump_log.h"
#include "deploy/simulated_device.h"
#include "deploy/socketcan_transport.h"

namespace ankletune::deploy {

struct TransportRequest {
  std::string iface;        // "sim" or a SocketCAN interface
  std::string replay_path;  // non-empty: replay instead of iface
  std::string log_path;     // non-empty: record the session
  std::string faults;       // non-empty: loopback faults (iface "sim" only)
  uint8_t node = 1;
  bool fd = false;
};

class TransportSession {
 public:
  // Throws TransportError (no such interface, no PF_CAN) or InputError
  // (unreadable replay log, a log path that cannot be written, bad faults).
  explicit TransportSession(const TransportRequest& request);
  ~TransportSession();
  CanTransport* transport() { return top_; }
  // Writes the log (if recording); returns its path or "".
  std::string Finish();
  SimulatedDevice* simulated_device() { return sim_.get(); }
  ReplayTransport* replay() { return replay_.get(); }

 private:
  TransportRequest request_;
  std::unique_ptr<SimulatedDevice> sim_;
  std::unique_ptr<SocketCanTransport> socket_;
  std::unique_ptr<ReplayTransport> replay_;
  std::unique_ptr<RecordingTransport> recorder_;
  CanTransport* top_ = nullptr;
  bool finished_ = false;
};

}  // namespace ankletune::deploy
