// Bus selection for push/rollback (see transport_session.h).
#include "deploy/transport_session.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "controllers/can_protocol.h"
#include "datasets/input_error.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;
namespace fs = std::filesystem;
namespace {

// The log is written at the end of the session; a path that cannot take it
// must stop the session before its first frame, not after the device acted.
void CheckLogWritable(const fs::path& path) {
  using datasets::InputError;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path.string() + ": --log names a directory");
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::create_directories(dir, ec);
  if (ec) throw InputError(path.string() + ": cannot create directory " + dir.string() + ": " +
                           ec.message());
  const std::string probe = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(path.string() + ": cannot write the log: " + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace

TransportSession::TransportSession(const TransportRequest& request) : request_(request) {
  if (!request_.faults.empty() && (request_.iface != "sim" || !request_.replay_path.empty())) {
    throw datasets::InputError("--faults '" + request_.faults +
                               "': fault injection is the simulated bus's: use --iface sim");
  }
  if (!request_.log_path.empty()) CheckLogWritable(request_.log_path);
  CanTransport* base = nullptr;
  if (!request_.replay_path.empty()) {
    replay_ = std::make_unique<ReplayTransport>(ReadCandumpLog(request_.replay_path),
                                                request_.replay_path);
    base = replay_.get();
  } else if (request_.iface == "sim") {
    SimulatedDeviceOptions o;
    o.node = request_.node;
    if (!request_.faults.empty()) {
      const FaultSpec spec = ParseFaultSpec(request_.faults);
      o.bus.faults = spec.faults;
      o.bus.seed = spec.seed;
    }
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
