// `ankletune rollback --iface can0 [--node N] [--fd] [--log FILE]`: makes the
// device's previous parameter set active again (at a safe instant), then
// reads back what is active.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/command.h"
#include "datasets/output_guard.h"
#include "deploy/can_host.h"
#include "deploy/transport_session.h"

namespace ankletune::app {
namespace {

struct RollbackArgs {
  deploy::TransportRequest bus;
  int node = 1;
  int timeout_ms = 20;
  int commit_timeout_s = 10;
};

void Setup(CLI::App& root) {
  auto args = std::make_shared<RollbackArgs>();
  CLI::App* cmd = root.add_subcommand("rollback", "Restore the device's previous parameter set");
  cmd->add_option("--iface", args->bus.iface, "CAN interface (can0, vcan0) or 'sim'");
  cmd->add_option("--node", args->node, "device node id")->check(CLI::Range(1, 127))
      ->capture_default_str();
  cmd->add_flag("--fd", args->bus.fd, "use CAN FD frames");
  cmd->add_option("--log", args->bus.log_path, "record the session as a candump log");
  cmd->add_option("--replay", args->bus.replay_path, "replay a recorded candump log");
  cmd->add_option("--timeout-ms", args->timeout_ms, "answer timeout per command")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  cmd->add_option("--commit-timeout-s", args->commit_timeout_s, "wait for a safe instant")
      ->check(CLI::Range(1, 600))->capture_default_str();
  cmd->callback([args] {
    if (args->bus.iface.empty() && args->bus.replay_path.empty()) {
      throw std::invalid_argument("--iface (e.g. can0, vcan0 or sim) or --replay is required");
    }
    datasets::OutputGuard()
        .Input(args->bus.replay_path, "--replay")
        .OutputFile("--log", args->bus.log_path)
        .Check();
    deploy::TransportRequest request = args->bus;
    request.node = static_cast<uint8_t>(args->node);
    deploy::TransportSession session(request);
    deploy::CanHostOptions o;
    o.node = static_cast<uint8_t>(args->node);
    o.fd = args->bus.fd;
    o.response_timeout_us = int64_t{args->timeout_ms} * 1000;
    o.commit_timeout_us = int64_t{args->commit_timeout_s} * 1000000;
    deploy::CanHost host(session.transport(), o);
    const deploy::PushResult r = host.Rollback();
    const std::string log = session.Finish();
    if (!log.empty()) std::printf("session recorded in %s\n", log.c_str());
    if (r.verdict != deploy::PushVerdict::kApplied) {
      throw std::runtime_error(std::string(deploy::PushVerdictName(r.verdict)) + ": " + r.message);
    }
    std::printf("%s\n", r.message.c_str());
  });
}

static CommandRegistrar reg("rollback", &Setup);

}  // namespace
}  // namespace ankletune::app
