// Verdict line and exit status of a push (see push_verdict.h).
#include "deploy/push_verdict.h"

#include <cstdio>

namespace ankletune::deploy {
namespace {

std::string Hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

std::string SetName(uint32_t crc, uint32_t generation) {
  return "CRC " + Hex32(crc) + ", generation " + std::to_string(generation);
}

}  // namespace

VerdictLine DescribePushVerdict(const PushResult& r, int node, const std::string& find_out) {
  switch (r.verdict) {
    case PushVerdict::kApplied: {
      const bool already = r.message.rfind("already active", 0) == 0;
      return {"applied: node " + std::to_string(node) + " runs " +
                  SetName(r.after.active_crc32, r.after.active_generation) + ", slot " +
                  std::to_string(r.after.active_slot) + (already ? " (it was already active)" : ""),
              kPushExitApplied};
    }
    case PushVerdict::kNotApplied: {
      std::string line = "not applied: " + r.message;
      if (r.after_known) {
        line += "; the device keeps " + SetName(r.after.active_crc32, r.after.active_generation);
      } else {
        line += "; the device keeps the set it had (no COMMIT was sent)";
      }
      return {line, kPushExitNotApplied};
    }
    case PushVerdict::kUnknown:
      break;
  }
  return UnknownVerdict(r.message + "; if the set was applied the device reports " +
                            SetName(r.pushed_crc32, r.pushed_generation),
                        find_out);
}

VerdictLine NothingSentVerdict(const std::string& why) {
  return {"not applied: " + why + " (nothing was sent)", kPushExitNothingSent};
}

VerdictLine UnknownVerdict(const std::string& why, const std::string& find_out) {
  return {"unknown: " + why + "; find out with: " + find_out, kPushExitUnknown};
}

std::string FindOutCommand(const std::string& iface, int node, bool fd) {
  if (iface.empty()) return "the replayed log (it holds every answer the device gave)";
  return "ankletune inspect --iface " + iface + " --node " + std::to_string(node) +
         (fd ? " --fd" : "");
}

}  // namespace ankletune::deploy
