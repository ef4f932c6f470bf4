// Host side of the parameter-download protocol (see can_host.h).
#include "deploy/can_host.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "controllers/can_protocol.h"
#include "controllers/parameter_block.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;
namespace {

uint32_t Code(c::CanAbortCode code) { return static_cast<uint32_t>(code); }

bool IsCommand(const CanFrame& f, c::CanCommand cs) {
  return f.data[0] == static_cast<uint8_t>(cs);
}

// Codes that describe the set or the device, not the transfer: retrying the
// same set cannot help.
bool IsRefusal(uint32_t code) {
  using A = c::CanAbortCode;
  if (code >= Code(A::kValidationBase) && code < Code(A::kValidationBase) + 0x100) return true;
  return code == Code(A::kProtocolVersion) || code == Code(A::kBadBlockSize) ||
         code == Code(A::kTooLarge) || code == Code(A::kSchemaMismatch) ||
         code == Code(A::kFirmwareIncompatible) || code == Code(A::kLengthMismatch);
}

// An ABORT answering request `cs` with `token`, carrying one of `codes`
// (kValidationBase stands for every validator code).
bool IsAbortWith(const CanFrame& f, c::CanCommand cs, uint8_t token,
                 std::initializer_list<c::CanAbortCode> codes) {
  if (!IsCommand(f, c::CanCommand::kAbort)) return false;
  if (f.data[1] != static_cast<uint8_t>(cs) || f.data[2] != token) return false;
  const uint32_t code = c::GetU32(f.data + 4);
  const uint32_t base = Code(c::CanAbortCode::kValidationBase);
  for (c::CanAbortCode a : codes) {
    if (Code(a) == code) return true;
    if (a == c::CanAbortCode::kValidationBase && code > base && code < base + 0x100) return true;
  }
  return false;
}

// The device's own timeout abort for the transfer with `token`.
bool IsTransferTimeout(const CanFrame& f, uint8_t token) {
  return IsCommand(f, c::CanCommand::kAbort) && f.data[1] == 0 && f.data[2] == token &&
         c::GetU32(f.data + 4) == Code(c::CanAbortCode::kTimeout);
}

bool SameStatus(const DeviceStatus& a, const DeviceStatus& b) {
  return a.active_crc32 == b.active_crc32 && a.active_generation == b.active_generation &&
         a.previous_crc32 == b.previous_crc32 &&
         a.previous_generation == b.previous_generation && a.flags == b.flags &&
         a.active_slot == b.active_slot;
}

constexpr int64_t kCommitPollUs = 20'000;

std::string Hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

}  // namespace

bool DeviceStatus::commit_pending() const { return (flags & c::kCanReadFlagCommitPending) != 0; }
bool DeviceStatus::previous_valid() const { return (flags & c::kCanReadFlagPreviousValid) != 0; }

const char* PushVerdictName(PushVerdict verdict) {
  switch (verdict) {
    case PushVerdict::kApplied: return "applied";
    case PushVerdict::kNotApplied: return "not applied";
    case PushVerdict::kUnknown: return "unknown";
  }
  return "unknown";
}

std::string DescribeAbort(uint32_t code) {
  std::string s = c::CanAbortReason(code);
  const uint32_t base = Code(c::CanAbortCode::kValidationBase);
  if (code > base && code < base + 0x100) {
    s += std::string(": ") +
         c::ParameterFaultName(static_cast<c::ParameterFault>(code - base));
  }
  return s + " (" + Hex32(code) + ")";
}

bool CanHostOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (node < c::kCanMinNode || node > c::kCanMaxNode) {
    return fail("node " + std::to_string(node) + " outside 1..127");
  }
  if (block_segments < 1 || block_segments > c::kCanMaxSeq) {
    return fail("block_segments " + std::to_string(block_segments) + " outside 1..127");
  }
  if (first_block_segments < 1 || first_block_segments > block_segments) {
    return fail("first_block_segments " + std::to_string(first_block_segments) +
                " outside 1..block_segments");
  }
  if (response_timeout_us <= 0 || commit_timeout_us <= 0) return fail("timeouts must be > 0");
  if (silence_tolerance_us < 0) return fail("silence tolerance must be >= 0");
  if (command_retries < 1 || max_transfers < 1) return fail("retries must be >= 1");
  if (firmware_min > firmware_max) return fail("firmware_min > firmware_max");
  return true;
}

CanHost::CanHost(CanTransport* transport, const CanHostOptions& options)
    : transport_(transport), options_(options) {
  std::string error;
  if (transport_ == nullptr) throw std::invalid_argument("CanHost: no transport");
  if (!options_.IsValid(&error)) throw std::invalid_argument("CanHost: " + error);
}

std::string CanHost::NodeName() const { return "node " + std::to_string(options_.node); }

void CanHost::Send(const CanFrame& frame) {
  transport_->Send(frame);
  ++frames_sent_;
}

std::optional<CanFrame> CanHost::ReceiveResponse(int64_t timeout_us) {
  const int64_t deadline = transport_->NowUs() + timeout_us;
  for (;;) {
    const int64_t left = deadline - transport_->NowUs();
    if (left < 0) return std::nullopt;
    std::optional<CanFrame> f = transport_->Receive(left);
    if (!f) return std::nullopt;
    if (f->id != c::kCanResponseIdBase + options_.node || f->len < 8 ||
        (f->flags & (c::kCanFlagError | c::kCanFlagRemote | c::kCanFlagExtended)) != 0) {
      continue;
    }
    ++frames_received_;
    return f;
  }
}

std::optional<CanFrame> CanHost::Exchange(const CanFrame& request,
                                          const std::function<bool(const CanFrame&)>& accept) {
  const int64_t start = transport_->NowUs();
  for (int attempt = 0;; ++attempt) {
    if (attempt >= options_.command_retries &&
        transport_->NowUs() - start >= options_.silence_tolerance_us) {
      break;
    }
    Send(request);
    const int64_t deadline = transport_->NowUs() + options_.response_timeout_us;
    for (;;) {
      const int64_t left = deadline - transport_->NowUs();
      if (left < 0) break;
      std::optional<CanFrame> f = ReceiveResponse(left);
      if (!f) break;
      if (accept(*f)) return f;
    }
  }
  return std::nullopt;
}

uint32_t CanHost::ReadValue(uint8_t selector, uint8_t* flags, uint8_t* slot) {
  const auto sel = static_cast<c::CanReadSelector>(selector);
  std::optional<CanFrame> f = Exchange(c::MakeRead(options_.node, options_.fd, sel),
                                       [&](const CanFrame& r) {
                                         return IsCommand(r, c::CanCommand::kReadAck) &&
                                                r.data[1] == selector;
                                       });
  if (!f) {
    throw NoAnswerError("no answer from " + NodeName() + " (READ, at least " +
                        std::to_string(options_.command_retries) + " attempts of " +
                        std::to_string(options_.response_timeout_us / 1000) + " ms over " +
                        std::to_string(options_.silence_tolerance_us / 1000) + " ms)");
  }
  if (flags) *flags = f->data[2];
  if (slot) *slot = f->data[3];
  return c::GetU32(f->data + 4);
}

DeviceStatus CanHost::ReadStatusOnce() {
  DeviceStatus s;
  s.active_crc32 = ReadValue(static_cast<uint8_t>(c::CanReadSelector::kActiveCrc), nullptr,
                             nullptr);
  s.active_generation =
      ReadValue(static_cast<uint8_t>(c::CanReadSelector::kActiveGeneration), nullptr, nullptr);
  s.previous_crc32 =
      ReadValue(static_cast<uint8_t>(c::CanReadSelector::kPreviousCrc), nullptr, nullptr);
  s.previous_generation = ReadValue(static_cast<uint8_t>(c::CanReadSelector::kPreviousGeneration),
                                    &s.flags, &s.active_slot);
  return s;
}

DeviceStatus CanHost::ReadStatus() {
  // Two consecutive identical reads: a corrupted answer, or a commit landing
  // between two reads, never passes for the device's state.
  DeviceStatus last = ReadStatusOnce();
  for (int i = 0; i < 2 * options_.command_retries; ++i) {
    DeviceStatus now = ReadStatusOnce();
    if (SameStatus(now, last)) return now;
    last = now;
  }
  throw NoAnswerError("status of " + NodeName() + " never read the same twice");
}

CanHost::Outcome CanHost::Transfer(const std::vector<uint8_t>& stream, uint32_t image_crc,
                                   int transfer, PushResult* result) {
  const uint8_t seg = options_.fd ? c::kCanFdSegmentBytes : c::kCanClassicSegmentBytes;
  const auto total = static_cast<uint32_t>(stream.size());
  const uint32_t nseg = (total + seg - 1) / seg;
  std::vector<uint32_t> crc_at(nseg + 1, 0);
  for (uint32_t i = 0; i < nseg; ++i) {
    const uint32_t n = std::min<uint32_t>(seg, total - i * seg);
    crc_at[i + 1] = c::Crc32Update(crc_at[i], stream.data() + i * seg, n);
  }
  token_ = static_cast<uint8_t>(token_ + 1);
  const uint8_t token = token_;
  const uint8_t node = options_.node;
  const bool fd = options_.fd;
  auto report = [&](uint32_t verified, const char* phase) {
    if (options_.progress) {
      options_.progress(PushProgress{std::min(verified * seg, total), total, transfer, phase});
    }
  };
  // `single_frame`: the refusal rests on one unverified frame (INITIATE and
  // its answer), which a corrupted frame could fake: believe it only when
  // the next transfer gets the same answer.
  auto on_abort = [&](const CanFrame& f, bool single_frame) {
    result->abort_code = c::GetU32(f.data + 4);
    const bool confirmed = !single_frame || unconfirmed_refusal_ == result->abort_code;
    if (single_frame) unconfirmed_refusal_ = result->abort_code;
    if (IsRefusal(result->abort_code) && confirmed) {
      result->refused = true;
      result->message = "device refused: " + DescribeAbort(result->abort_code);
      return Outcome::kRefused;
    }
    result->message = "transfer interrupted: " + DescribeAbort(result->abort_code);
    return Outcome::kRetry;
  };

  using A = c::CanAbortCode;
  using C = c::CanCommand;
  std::optional<CanFrame> r = Exchange(c::MakeInitiate(node, fd, token, total), [&](const CanFrame& f) {
    return (IsCommand(f, C::kInitiateAck) && f.data[3] == token) ||
           IsAbortWith(f, C::kInitiate, token,
                       {A::kProtocolVersion, A::kBadBlockSize, A::kTooLarge, A::kLengthMismatch});
  });
  if (!r) {
    result->message = "no answer from " + NodeName() + " to INITIATE";
    return Outcome::kNoAnswer;
  }
  if (IsCommand(*r, C::kAbort)) return on_abort(*r, true);
  if (c::GetU32(r->data + 4) < total) {
    const uint32_t pseudo = Code(A::kTooLarge);
    result->message = "device capacity " + std::to_string(c::GetU32(r->data + 4)) +
                      " bytes < set of " + std::to_string(total) + " bytes";
    if (unconfirmed_refusal_ == pseudo) {
      result->refused = true;
      result->message = "device refused: " + result->message;
      return Outcome::kRefused;
    }
    unconfirmed_refusal_ = pseudo;
    return Outcome::kRetry;
  }
  unconfirmed_refusal_ = 0;
  const uint32_t max_blk =
      std::max<uint32_t>(1, std::min<uint32_t>(options_.block_segments, r->data[2]));
  // Block length adapts to the bus: halves when a block came through less
  // than half, doubles back after a clean one (every loss costs the rest of
  // its block, since the device takes segments in order only).
  uint32_t blk = std::min<uint32_t>(max_blk, static_cast<uint32_t>(options_.first_block_segments));

  uint32_t pos = 0;
  bool verify_only = false;
  const uint64_t max_rounds = (nseg / blk + 1) * 40 + 100;
  report(0, "sending");
  for (uint64_t round = 0;; ++round) {
    if (round > max_rounds) {
      result->message = "transfer made no progress after " + std::to_string(round) + " blocks";
      return Outcome::kRetry;
    }
    uint32_t end = pos;
    if (!verify_only) {
      end = std::min(pos + blk, nseg);
      for (uint32_t i = pos; i < end; ++i) {
        const uint32_t n = std::min<uint32_t>(seg, total - i * seg);
        Send(c::MakeSegment(node, fd, i, i + 1 == nseg, stream.data() + i * seg,
                            static_cast<uint8_t>(n)));
        ++result->segments_sent;
      }
    }
    r = Exchange(c::MakeBlockEnd(node, fd, token, static_cast<uint16_t>(end), crc_at[end]),
                 [&](const CanFrame& f) {
                   return (IsCommand(f, C::kBlockAck) && f.data[1] == token) ||
                          IsTransferTimeout(f, token) ||
                          IsAbortWith(f, C::kBlockEnd, token,
                                      {A::kNoTransfer, A::kSchemaMismatch,
                                       A::kFirmwareIncompatible, A::kLengthMismatch,
                                       A::kBadEnvelope});
                 });
    if (!r) {
      result->message = "no answer from " + NodeName() + " to BLOCK_END";
      return Outcome::kRetry;
    }
    if (IsCommand(*r, C::kAbort)) {
      // The envelope is verified before it is judged, but a length mismatch
      // there can stem from a garbled INITIATE length: retry that one.
      if (c::GetU32(r->data + 4) == Code(A::kLengthMismatch)) {
        result->abort_code = Code(A::kLengthMismatch);
        result->message = "transfer interrupted: " + DescribeAbort(result->abort_code);
        return Outcome::kRetry;
      }
      return on_abort(*r, false);
    }
    const uint32_t p = static_cast<uint32_t>(r->data[2]) | (static_cast<uint32_t>(r->data[3]) << 8);
    const uint32_t crc = c::GetU32(r->data + 4);
    if (p > nseg) {
      verify_only = false;  // a garbled answer: resend the block
      continue;
    }
    if (crc == crc_at[p]) {
      if (!verify_only && end > pos) {
        const uint32_t gained = p > pos ? p - pos : 0;
        if (gained == end - pos) {
          blk = std::min(max_blk, blk * 2);
        } else if (2 * gained < end - pos) {
          blk = std::max<uint32_t>(std::min<uint32_t>(4, max_blk), blk / 2);
        }
      }
      pos = p;
      verify_only = false;
      report(pos, "sending");
      if (pos == nseg) break;
    } else {
      // The device holds unverified bytes that differ from ours: make it
      // check them (it rewinds to its last verified block).
      pos = p;
      verify_only = true;
    }
  }

  r = Exchange(c::MakeEnd(node, fd, token, image_crc), [&](const CanFrame& f) {
    return (IsCommand(f, C::kEndAck) && c::GetU32(f.data + 4) == image_crc) ||
           (IsCommand(f, C::kBlockAck) && f.data[1] == token) ||
           IsAbortWith(f, C::kEnd, token,
                       {A::kCrcMismatch, A::kValidationBase, A::kNoTransfer, A::kLengthMismatch,
                        A::kBadSequence});
  });
  if (!r) {
    result->message = "no answer from " + NodeName() + " to END";
    return Outcome::kRetry;
  }
  if (IsCommand(*r, C::kAbort)) return on_abort(*r, false);
  if (IsCommand(*r, C::kBlockAck)) {
    result->message = "device had not verified the whole image at END";
    return Outcome::kRetry;
  }
  report(nseg, "staged");
  return Outcome::kOk;
}

CanHost::Outcome CanHost::CommitAndWait(bool rollback, uint32_t crc, uint32_t generation,
                                        PushResult* result) {
  using A = c::CanAbortCode;
  const uint8_t node = options_.node;
  const bool fd = options_.fd;
  auto send_commit = [&]() -> Outcome {
    for (int i = 0; i < 4; ++i) {
      const CanFrame req = rollback ? c::MakeRollback(node, fd, crc) : c::MakeCommit(node, fd, crc);
      commit_sent_ = true;
      result->commit_sent = true;
      std::optional<CanFrame> r = Exchange(req, [&](const CanFrame& f) {
        return (IsCommand(f, c::CanCommand::kCommitAck) && c::GetU32(f.data + 4) == crc) ||
               IsAbortWith(f, rollback ? c::CanCommand::kRollback : c::CanCommand::kCommit, 0,
                           {rollback ? A::kNoPrevious : A::kNothingStaged});
      });
      if (!r) {
        result->message = "no answer from " + NodeName() + (rollback ? " to ROLLBACK" : " to COMMIT");
        return Outcome::kNoAnswer;
      }
      if (IsCommand(*r, c::CanCommand::kCommitAck)) return Outcome::kOk;
      result->abort_code = c::GetU32(r->data + 4);
      result->message = "device refused: " + DescribeAbort(result->abort_code);
    }
    result->refused = true;
    return Outcome::kRefused;
  };
  Outcome o = send_commit();
  if (o != Outcome::kOk) return o;
  const int64_t deadline = transport_->NowUs() + options_.commit_timeout_us;
  int resends = 0;
  for (;;) {
    // Cheap poll (one READ); the full, agreed status only once it looks done.
    uint8_t flags = 0;
    DeviceStatus s;
    try {
      const uint32_t active =
          ReadValue(static_cast<uint8_t>(c::CanReadSelector::kActiveCrc), &flags, nullptr);
      s.flags = flags;
      if (active == crc) {
        s = ReadStatus();
        if (s.active_crc32 == crc && s.active_generation == generation) return Outcome::kOk;
      }
    } catch (const NoAnswerError& e) {
      // The device has the COMMIT and may apply it at its next safe instant:
      // only a read-back can tell.
      result->message = std::string("after COMMIT, ") + e.what();
      return Outcome::kNoAnswer;
    }
    if (transport_->NowUs() > deadline) {
      result->message = "no safe instant within " +
                        std::to_string(options_.commit_timeout_us / 1000) +
                        " ms: commit cancelled";
      return Outcome::kRetry;
    }
    if (!s.commit_pending()) {
      // The device lost the pending commit (a reset): ask again.
      if (++resends > 8) return Outcome::kRetry;
      o = send_commit();
      if (o != Outcome::kOk) return o;
    }
    if (options_.progress) options_.progress(PushProgress{0, 0, 0, "waiting for a safe instant"});
    // Let time pass (the device's gait reaches swing or standstill).
    while (ReceiveResponse(kCommitPollUs)) {
    }
  }
}

void CanHost::FinishWithReadBack(uint32_t crc, uint32_t generation, PushResult* result) {
  try {
    DeviceStatus s = ReadStatus();
    // A commit still pending could land after our verdict: cancel it and
    // read again until nothing is pending.
    for (int i = 0; i < 2 * options_.command_retries && s.commit_pending(); ++i) {
      Send(c::MakeAbort(c::kCanCommandIdBase + options_.node, options_.fd,
                        Code(c::CanAbortCode::kHostAbort)));
      s = ReadStatus();
    }
    result->after = s;
    result->after_known = true;
    if (s.commit_pending()) {
      result->verdict = PushVerdict::kUnknown;
      result->message += "; a commit is still pending on the device";
    } else {
      result->verdict = s.active_crc32 == crc && s.active_generation == generation
                            ? PushVerdict::kApplied
                            : PushVerdict::kNotApplied;
    }
  } catch (const std::exception& e) {  // NoAnswerError, TransportError (bus off, link down)
    // Without COMMIT the device cannot have changed its active set.
    result->verdict = commit_sent_ ? PushVerdict::kUnknown : PushVerdict::kNotApplied;
    result->message += std::string(result->message.empty() ? "" : "; ") +
                       "read-back failed: " + e.what();
  }
  result->frames_sent = frames_sent_;
  result->frames_received = frames_received_;
}

PushResult CanHost::Push(const std::vector<uint8_t>& image, uint16_t schema_id,
                         uint32_t generation) {
  PushResult result;
  if (image.empty() || image.size() > 0xFFFFFF) {
    throw std::invalid_argument("CanHost::Push: image of " + std::to_string(image.size()) +
                                " bytes");
  }
  if (!c::CanImageSealed(image.data(), static_cast<uint32_t>(image.size()))) {
    throw std::invalid_argument("CanHost::Push: the image does not end with its own CRC-32 seal");
  }
  const uint32_t crc = c::CanImageId(image.data(), static_cast<uint32_t>(image.size()));
  result.pushed_crc32 = crc;
  result.pushed_generation = generation;
  commit_sent_ = false;
  try {
    result.before = ReadStatus();
  } catch (const std::exception& e) {  // NoAnswerError, TransportError
    result.verdict = PushVerdict::kNotApplied;
    result.message = e.what();
    result.frames_sent = frames_sent_;
    return result;
  }
  // The token depends only on what is pushed and what the device reported,
  // so replaying a recorded session reproduces every frame.
  token_ = static_cast<uint8_t>(crc ^ (crc >> 8) ^ (crc >> 16) ^ (crc >> 24) ^
                                result.before.active_crc32);
  if (result.before.active_crc32 == crc && result.before.active_generation == generation) {
    result.verdict = PushVerdict::kApplied;
    result.after = result.before;
    result.after_known = true;
    result.message = "already active on " + NodeName();
    return result;
  }
  std::vector<uint8_t> stream(c::kCanEnvelopeBytes + image.size());
  c::CanEnvelope env{schema_id, options_.firmware_min, options_.firmware_max, generation,
                     static_cast<uint32_t>(image.size()), crc};
  c::EncodeEnvelope(env, stream.data());
  std::copy(image.begin(), image.end(), stream.begin() + c::kCanEnvelopeBytes);

  Outcome o = Outcome::kRetry;
  try {
    for (int t = 1; t <= options_.max_transfers && o == Outcome::kRetry; ++t) {
      result.transfers = t;
      o = Transfer(stream, crc, t, &result);
    }
    if (o == Outcome::kOk) {
      o = CommitAndWait(false, crc, generation, &result);
    } else if (o == Outcome::kRetry) {
      result.message = "transfer failed after " + std::to_string(result.transfers) +
                       " attempts; last: " + result.message;
    }
  } catch (const TransportError& e) {
    o = Outcome::kNoAnswer;
    result.message = std::string("bus failed: ") + e.what();
  }
  if (o == Outcome::kOk) result.message.clear();
  FinishWithReadBack(crc, generation, &result);
  if (result.verdict == PushVerdict::kApplied) {
    // The read-back is the verdict: a trouble on the way (a lost
    // COMMIT_ACK) stays a note beside the applied line.
    result.note = result.message;
    result.message = "applied on " + NodeName() + ": CRC " + Hex32(crc) + ", generation " +
                     std::to_string(generation);
  }
  return result;
}

PushResult CanHost::Rollback() {
  PushResult result;
  commit_sent_ = false;
  try {
    result.before = ReadStatus();
  } catch (const std::exception& e) {  // NoAnswerError, TransportError
    result.verdict = PushVerdict::kNotApplied;
    result.message = e.what();
    return result;
  }
  if (!result.before.previous_valid()) {
    result.verdict = PushVerdict::kNotApplied;
    result.refused = true;
    result.after = result.before;
    // Only a push that began (staged or receiving) overwrites the previous
    // slot; otherwise the device never had a set committed before this one.
    const bool push_began =
        (result.before.flags & (c::kCanReadFlagStaged | c::kCanReadFlagReceiving)) != 0;
    result.message = push_began
        ? "device has no previous set to restore (a push began since the last commit and "
          "its staged set took the previous one's place)"
        : "device has no previous set to restore: no set was committed before the active one "
          "(a fresh device, or its only push so far)";
    return result;
  }
  const uint32_t crc = result.before.previous_crc32;
  const uint32_t generation = result.before.previous_generation;
  result.pushed_crc32 = crc;
  result.pushed_generation = generation;
  Outcome o = Outcome::kNoAnswer;
  try {
    o = CommitAndWait(true, crc, generation, &result);
  } catch (const TransportError& e) {
    result.message = std::string("bus failed: ") + e.what();
  }
  if (o == Outcome::kOk) result.message.clear();
  FinishWithReadBack(crc, generation, &result);
  if (result.verdict == PushVerdict::kApplied) {
    result.note = result.message;
    result.message = "restored previous set on " + NodeName() + ": CRC " + Hex32(crc) +
                     ", generation " + std::to_string(generation);
  }
  return result;
}

}  // namespace ankletune::deploy
