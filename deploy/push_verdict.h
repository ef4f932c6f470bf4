// The one verdict line every ending of `ankletune push` (and `rollback`)
// prints, and the exit status that goes with it (docs/can-protocol.md,
// "Verdicts and exit codes"):
//   0  applied      "applied: node N runs CRC 0x…, generation G, slot S"
//   2  not applied  refused before the first frame (file, options, log path,
//                   --faults): "not applied: <why> (nothing was sent)"
//   3  not applied  the device kept its set (it refused, the transfer failed,
//                   no safe instant, or no answer before COMMIT)
//   4  unknown      COMMIT went out but the device could not be read back:
//                   the line names the command that reads its active set.
#pragma once

#include <string>

#include "deploy/can_host.h"

namespace ankletune::deploy {

inline constexpr int kPushExitApplied = 0;
inline constexpr int kPushExitNothingSent = 2;
inline constexpr int kPushExitNotApplied = 3;
inline constexpr int kPushExitUnknown = 4;

struct VerdictLine {
  std::string text;  // one line, no newline
  int exit_code = kPushExitUnknown;
};

// `find_out` is the command that reads the device's active set, e.g.
// "ankletune inspect --iface can0 --node 1".
VerdictLine DescribePushVerdict(const PushResult& result, int node, const std::string& find_out);
VerdictLine NothingSentVerdict(const std::string& why);
// For an exception escaping a push after frames went out: its outcome
// cannot be told from here.
VerdictLine UnknownVerdict(const std::string& why, const std::string& find_out);

// "ankletune inspect --iface IFACE --node N [--fd]" (or, for a replayed
// session, a hint that the recording holds the answers).
std::string FindOutCommand(const std::string& iface, int node, bool fd);

}  // namespace ankletune::deploy
