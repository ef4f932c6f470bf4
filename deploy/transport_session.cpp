// Bus selection for push/rollback (see transport_session.h).
#include "deploy/transport_session.h"

#include <chrono>

#include "controllers/can_protocol.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;

TransportSession::TransportSession(const TransportRequest& request) : request_(request) {
  CanTransport* base = nullptr;
  if (!request_.replay_path.empty()) {
    replay_ = std::make_unique<ReplayTransport>(ReadCandumpLog(request_.replay_path),
                                                request_.replay_path);
    base = replay_.get();
  } else if (request_.iface == "sim") {
    SimulatedDeviceOptions o;
    o.node = request_.node;
    sim_ = std::make_unique<SimulatedDevice>(o, c::MakeDefaultParameterBlock());
    base = &sim_->bus();
  } else {
    SocketCanOptions o;
    o.iface = request_.iface;
    o.fd = request_.fd;
    o.receive_ids = {c::kCanResponseIdBase + request_.node};
    socket_ = std::make_unique<SocketCanTransport>(o);
    base = socket_.get();
  }
  top_ = base;
  if (!request_.log_path.empty()) {
    const int64_t epoch_us = std::chrono::duration_cast<std::chrono::microseconds>(
                                 std::chrono::system_clock::now().time_since_epoch())
                                 .count();
    recorder_ = std::make_unique<RecordingTransport>(
        base, request_.iface.empty() ? std::string("can0") : request_.iface, epoch_us);
    top_ = recorder_.get();
  }
}

TransportSession::~TransportSession() {
  if (!finished_) {
    try {
      Finish();
    } catch (...) {
      // A destructor must not throw; Finish() reports failures when called.
    }
  }
}

std::string TransportSession::Finish() {
  finished_ = true;
  if (!recorder_) return "";
  recorder_->Save(request_.log_path);
  return request_.log_path;
}

}  // namespace ankletune::deploy
