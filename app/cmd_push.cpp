// `ankletune push FILE --iface can0 [--node N] [--fd] [--log FILE]`: sends a
// parameter set to the device as one transaction (deploy/can_host.h). The
// file is validated before any frame is sent; `--iface sim` talks to an
// in-process simulated device; `--replay LOG` replays a recorded session
// instead of a bus; `--log LOG` records this one.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/command.h"
#include "datasets/output_guard.h"
#include "deploy/push_file.h"
#include "deploy/push_progress.h"
#include "deploy/transport_session.h"

namespace ankletune::app {
namespace {

struct PushArgs {
  std::string file;
  deploy::TransportRequest bus;
  int node = 1;
  int timeout_ms = 20;
  int retries = 12;
  int commit_timeout_s = 10;
  bool quiet = false;
};

void Run(const PushArgs& a) {
  if (a.bus.iface.empty() && a.bus.replay_path.empty()) {
    throw std::invalid_argument("--iface (e.g. can0, vcan0 or sim) or --replay is required");
  }
  datasets::OutputGuard()
      .Input(a.file, "parameter file")
      .Input(a.bus.replay_path, "--replay")
      .OutputFile("--log", a.bus.log_path)
      .Check();
  // Parse and validate first: a bad file never reaches the bus.
  const deploy::ParameterSet set = deploy::ReadParameterSet(a.file);
  deploy::TransportRequest request = a.bus;
  request.node = static_cast<uint8_t>(a.node);
  deploy::TransportSession session(request);
  deploy::CanHostOptions o;
  o.node = static_cast<uint8_t>(a.node);
  o.fd = a.bus.fd;
  o.response_timeout_us = int64_t{a.timeout_ms} * 1000;
  o.command_retries = a.retries;
  o.commit_timeout_us = int64_t{a.commit_timeout_s} * 1000000;
  if (!a.quiet) o.progress = deploy::StderrProgressBar();
  const int64_t t0 = session.transport()->NowUs();
  const deploy::PushResult r = deploy::PushParameterSet(set, a.file, session.transport(), o);
  const int64_t t1 = session.transport()->NowUs();
  if (!a.quiet) deploy::EndProgressLine();
  const std::string log = session.Finish();
  if (!log.empty()) std::printf("session recorded in %s\n", log.c_str());
  if (r.verdict != deploy::PushVerdict::kApplied) {
    throw std::runtime_error(std::string(deploy::PushVerdictName(r.verdict)) + ": " + r.message);
  }
  std::printf("%s\n", r.message.c_str());
  std::printf("%.1f ms, %d transfer(s), %llu frames sent, %llu received; previous set crc32 "
              "0x%08x generation %u kept for rollback\n",
              static_cast<double>(t1 - t0) * 1e-3, r.transfers,
              static_cast<unsigned long long>(r.frames_sent),
              static_cast<unsigned long long>(r.frames_received),
              static_cast<unsigned>(r.after.previous_crc32),
              static_cast<unsigned>(r.after.previous_generation));
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<PushArgs>();
  CLI::App* cmd = root.add_subcommand(
      "push", "Send a parameter set to the device over SocketCAN (staged, then committed)");
  cmd->add_option("file", args->file, "parameter set (json, bin or header)")->required();
  cmd->add_option("--iface", args->bus.iface, "CAN interface (can0, vcan0) or 'sim'");
  cmd->add_option("--node", args->node, "device node id")->check(CLI::Range(1, 127))
      ->capture_default_str();
  cmd->add_flag("--fd", args->bus.fd, "use CAN FD frames (63-byte segments)");
  cmd->add_option("--log", args->bus.log_path, "record the session as a candump log");
  cmd->add_option("--replay", args->bus.replay_path, "replay a recorded candump log instead of a bus");
  cmd->add_option("--timeout-ms", args->timeout_ms, "answer timeout per command")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  cmd->add_option("--retries", args->retries, "attempts per command")
      ->check(CLI::Range(1, 100))->capture_default_str();
  cmd->add_option("--commit-timeout-s", args->commit_timeout_s,
                  "how long to wait for a safe instant (swing or standstill)")
      ->check(CLI::Range(1, 600))->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "no progress bar");
  cmd->callback([args] { Run(*args); });
}

static CommandRegistrar reg("push", &Setup);

}  // namespace
}  // namespace ankletune::app
