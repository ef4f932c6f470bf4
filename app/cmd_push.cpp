// `ankletune push FILE --iface can0 [--node N] [--fd] [--log FILE]`: sends a
// parameter set to the device as one transaction (deploy/can_host.h). The
// file, the options, the log path and --faults are checked before any frame
// is sent; `--iface sim` talks to an in-process simulated device (with
// `--faults` injected on its bus); `--replay LOG` replays a recorded session
// instead of a bus; `--log LOG` records this one. Every ending prints one
// verdict line with its own exit status (deploy/push_verdict.h).
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/command.h"
#include "datasets/output_guard.h"
#include "deploy/push_file.h"
#include "deploy/push_progress.h"
#include "deploy/push_verdict.h"
#include "deploy/transport_session.h"

namespace ankletune::app {
namespace {

struct PushArgs {
  std::string file;
  deploy::TransportRequest bus;
  int node = 1;
  int timeout_ms = 20;
  int retries = 12;
  int silence_ms = 2000;
  int commit_timeout_s = 10;
  bool quiet = false;
};

deploy::VerdictLine Push(const PushArgs& a) {
  // Everything that can be checked before the first frame.
  deploy::ParameterSet set;
  deploy::CanHostOptions o;
  std::unique_ptr<deploy::TransportSession> session;
  try {
    if (a.bus.iface.empty() && a.bus.replay_path.empty()) {
      throw std::invalid_argument("--iface (e.g. can0, vcan0 or sim) or --replay is required");
    }
    // Ranges checked here rather than by the parser, so that a value out of
    // range still ends in a verdict line.
    auto range = [](const char* name, int v, int lo, int hi) {
      if (v < lo || v > hi) {
        throw std::invalid_argument(std::string(name) + " " + std::to_string(v) +
                                    " outside [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "]");
      }
    };
    range("--node", a.node, 1, 127);
    range("--timeout-ms", a.timeout_ms, 1, 10000);
    range("--retries", a.retries, 1, 100);
    range("--silence-tolerance-ms", a.silence_ms, 0, 600000);
    range("--commit-timeout-s", a.commit_timeout_s, 1, 600);
    datasets::OutputGuard()
        .Input(a.file, "parameter file")
        .Input(a.bus.replay_path, "--replay")
        .OutputFile("--log", a.bus.log_path)
        .Check();
    set = deploy::ReadParameterSet(a.file);
    deploy::ValidateParameterSet(set, a.file);
    o.node = static_cast<uint8_t>(a.node);
    o.fd = a.bus.fd;
    o.response_timeout_us = int64_t{a.timeout_ms} * 1000;
    o.command_retries = a.retries;
    o.silence_tolerance_us = int64_t{a.silence_ms} * 1000;
    o.commit_timeout_us = int64_t{a.commit_timeout_s} * 1000000;
    o.firmware_min = set.firmware_min;
    o.firmware_max = set.firmware_max;
    std::string why;
    if (!o.IsValid(&why)) throw std::invalid_argument(why);
    deploy::TransportRequest request = a.bus;
    request.node = static_cast<uint8_t>(a.node);
    session = std::make_unique<deploy::TransportSession>(request);
  } catch (const std::exception& e) {
    return deploy::NothingSentVerdict(e.what());
  }
  const std::string find_out = deploy::FindOutCommand(a.bus.iface, a.node, a.bus.fd);
  if (!a.quiet) o.progress = deploy::StderrProgressBar();
  deploy::VerdictLine verdict;
  deploy::PushResult r;
  const int64_t t0 = session->transport()->NowUs();
  try {
    r = deploy::PushParameterSet(set, a.file, session->transport(), o);
    verdict = deploy::DescribePushVerdict(r, a.node, find_out);
  } catch (const std::exception& e) {
    verdict = deploy::UnknownVerdict(e.what(), find_out);
  }
  const int64_t t1 = session->transport()->NowUs();
  if (!a.quiet) deploy::EndProgressLine();
  if (!r.note.empty()) std::fprintf(stderr, "note: %s\n", r.note.c_str());
  try {
    const std::string log = session->Finish();
    if (!log.empty()) std::printf("session recorded in %s\n", log.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warning: session log not written: %s\n", e.what());
  }
  if (verdict.exit_code != deploy::kPushExitUnknown) {
    std::printf("%.1f ms, %d transfer(s), %llu frames sent, %llu received\n",
                static_cast<double>(t1 - t0) * 1e-3, r.transfers,
                static_cast<unsigned long long>(r.frames_sent),
                static_cast<unsigned long long>(r.frames_received));
  }
  if (verdict.exit_code == deploy::kPushExitApplied && r.after.previous_valid()) {
    std::printf("previous set CRC 0x%08X generation %u kept for rollback\n",
                static_cast<unsigned>(r.after.previous_crc32),
                static_cast<unsigned>(r.after.previous_generation));
  }
  return verdict;
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<PushArgs>();
  CLI::App* cmd = root.add_subcommand(
      "push", "Send a parameter set to the device over SocketCAN (staged, then committed)");
  cmd->add_option("file", args->file, "parameter set (json, bin or header)")->required();
  cmd->add_option("--iface", args->bus.iface, "CAN interface (can0, vcan0) or 'sim'");
  cmd->add_option("--node", args->node, "device node id (1..127)")->capture_default_str();
  cmd->add_flag("--fd", args->bus.fd, "use CAN FD frames (63-byte segments)");
  cmd->add_option("--log", args->bus.log_path, "record the session as a candump log");
  cmd->add_option("--replay", args->bus.replay_path, "replay a recorded candump log instead of a bus");
  cmd->add_option("--faults", args->bus.faults,
                  "with --iface sim: faults on the simulated bus, e.g. "
                  "drop=0.1,corrupt=0.01,reorder=0.05,duplicate=0.01,delay=0.01,reset=0.001,"
                  "seed=7 (probabilities per frame) and outage=START+DURATION (ms, START may be "
                  "'commit', DURATION 'forever')");
  cmd->add_option("--timeout-ms", args->timeout_ms,
                  "answer timeout per command attempt (1..10000)")->capture_default_str();
  cmd->add_option("--retries", args->retries, "least attempts per command (1..100)")
      ->capture_default_str();
  cmd->add_option("--silence-tolerance-ms", args->silence_ms,
                  "how long a silent node is asked again before a command gives up (the "
                  "default rides out a 1 s bus outage; 0..600000)")->capture_default_str();
  cmd->add_option("--commit-timeout-s", args->commit_timeout_s,
                  "how long to wait for a safe instant, swing or standstill (1..600)")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "no progress bar");
  cmd->footer(
      "Every push ends with one verdict line on stdout and its exit status:\n"
      "  0  applied: node N runs CRC 0x..., generation G, slot S\n"
      "  2  not applied: <why> (nothing was sent): file, options, --log path or --faults refused\n"
      "  3  not applied: <why>; the device keeps its set (refused, transfer failed, no safe\n"
      "     instant, no answer before COMMIT)\n"
      "  4  unknown: <why>; find out with: ankletune inspect --iface IFACE --node N\n"
      "     (COMMIT went out, the read-back failed)\n"
      "A command line the parser cannot read (an unknown option, a word where a number\n"
      "belongs) is refused by it before anything, with its usage message.\n"
      "See docs/can-protocol.md, \"Verdicts and exit codes\".");
  cmd->callback([args] {
    const deploy::VerdictLine v = Push(*args);
    std::printf("%s\n", v.text.c_str());
    std::fflush(stdout);
    ExitCode() = v.exit_code;
  });
}

static CommandRegistrar reg("push", &Setup);

}  // namespace
}  // namespace ankletune::app
