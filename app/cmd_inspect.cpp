// `ankletune inspect FILE`: shows a parameter set (json, bin or header) with
// units, its provenance, CRC and the device validator's verdict. A file the
// validator refuses is reported as an error with the reason.
// `ankletune inspect --iface can0 --node N`: reads the device's active and
// previous sets (CRC, generation, slot, a pending commit) over CAN: what
// settles a push whose verdict was "unknown".
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/command.h"
#include "datasets/atomic_file.h"
#include "deploy/can_host.h"
#include "deploy/parameter_report.h"
#include "deploy/parameter_set.h"
#include "deploy/transport_session.h"

namespace ankletune::app {
namespace {

struct InspectArgs {
  std::string path;
  deploy::TransportRequest bus;
  int node = 1;
  int timeout_ms = 20;
};

void InspectDevice(const InspectArgs& a) {
  deploy::TransportRequest request = a.bus;
  request.node = static_cast<uint8_t>(a.node);
  deploy::TransportSession session(request);
  deploy::CanHostOptions o;
  o.node = static_cast<uint8_t>(a.node);
  o.fd = a.bus.fd;
  o.response_timeout_us = int64_t{a.timeout_ms} * 1000;
  deploy::CanHost host(session.transport(), o);
  const deploy::DeviceStatus s = host.ReadStatus();
  std::printf("node %d: active CRC 0x%08X, generation %u, slot %u; previous CRC 0x%08X, "
              "generation %u (%s); commit %s\n",
              a.node, static_cast<unsigned>(s.active_crc32),
              static_cast<unsigned>(s.active_generation), static_cast<unsigned>(s.active_slot),
              static_cast<unsigned>(s.previous_crc32),
              static_cast<unsigned>(s.previous_generation),
              s.previous_valid() ? "kept for rollback" : "not restorable",
              s.commit_pending() ? "pending" : "not pending");
  session.Finish();
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = root.add_subcommand(
      "inspect", "Show a parameter set file with units, or what a device holds (--iface)");
  cmd->add_option("file", args->path, "parameter set: .json, .bin or generated header");
  cmd->add_option("--iface", args->bus.iface,
                  "read the device's active set over this CAN interface (can0, vcan0, sim)");
  cmd->add_option("--node", args->node, "device node id")->check(CLI::Range(1, 127))
      ->capture_default_str();
  cmd->add_flag("--fd", args->bus.fd, "use CAN FD frames");
  cmd->add_option("--timeout-ms", args->timeout_ms, "answer timeout per command attempt")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  cmd->callback([args] {
    if (args->path.empty() == args->bus.iface.empty()) {
      throw std::invalid_argument("give a parameter set FILE or --iface (a device), not both");
    }
    if (!args->bus.iface.empty()) {
      InspectDevice(*args);
      return;
    }
    const std::string content = datasets::ReadFile(args->path);
    const deploy::ParameterFormat format = deploy::DetectParameterFormat(content, args->path);
    const deploy::ParameterSet set = deploy::ParseParameterSet(content, args->path);
    std::fputs(deploy::DescribeParameterSet(set, args->path, format).c_str(), stdout);
  });
}

static CommandRegistrar reg("inspect", &Setup);

}  // namespace
}  // namespace ankletune::app
