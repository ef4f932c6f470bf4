// Linux SocketCAN transport: a raw CAN_RAW socket (optionally with CAN FD
// frames enabled) bound to a named interface, with receive filters, error
// frames, and bus-off reported as a TransportError.
//
// Errors say what happened: "PF_CAN sockets are not available on this
// kernel", "no such CAN interface 'can0'", "can0 does not support CAN FD",
// "bus-off on can0", "can0 is down". Where the kernel has no PF_CAN (this
// project's CI machines) the code still compiles; the frame conversion is
// tested on its own and the live test skips with SocketCanAvailable()'s
// reason.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "deploy/can_transport.h"

struct canfd_frame;

namespace ankletune::deploy {

struct SocketCanOptions {
  std::string iface = "can0";
  bool fd = false;
  // Standard identifiers to receive (exact match); empty = everything.
  std::vector<uint32_t> receive_ids;
  bool error_frames = true;  // receive controller/bus error frames
};

// True when socket(PF_CAN, SOCK_RAW, CAN_RAW) works here; otherwise *why
// says why (e.g. "Address family not supported by protocol").
bool SocketCanAvailable(std::string* why);

// Frame conversion to and from the kernel's struct canfd_frame (also used
// for classic frames: struct can_frame is its 16-byte prefix). `*mtu` is
// CAN_MTU or CANFD_MTU, the byte count to write().
void ToKernelFrame(const CanFrame& frame, canfd_frame* out, size_t* mtu);
CanFrame FromKernelFrame(const canfd_frame& in, size_t bytes_read);

// What an error frame says, for messages ("bus-off", "controller: RX
// passive", "no ACK", ...).
std::string DescribeErrorFrame(const CanFrame& frame);

class SocketCanTransport final : public CanTransport {
 public:
  explicit SocketCanTransport(const SocketCanOptions& options);  // throws TransportError
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  void Send(const CanFrame& frame) override;
  // Error frames are not returned: bus-off throws, others are counted.
  std::optional<CanFrame> Receive(int64_t timeout_us) override;
  int64_t NowUs() override;

  uint64_t error_frames() const { return error_frames_; }
  const std::string& last_error() const { return last_error_; }

 private:
  SocketCanOptions options_;
  int fd_ = -1;
  uint64_t error_frames_ = 0;
  std::string last_error_;
};

}  // namespace ankletune::deploy
