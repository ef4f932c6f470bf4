// Host side of the parameter-download protocol (controllers/can_protocol.h,
// docs/can-protocol.md): pushes an image to a device as one transaction,
// rolls back to the previous set, reads the device's status.
//
// A push: read the status; INITIATE; stream the envelope + image in blocks
// of numbered segments, each block closed by BLOCK_END with the running
// CRC-32, resuming from the position the BLOCK_ACK reports (and forcing a
// re-verify when the device's running CRC disagrees); END; COMMIT (the
// device applies it at a safe instant, the host polls until it has, or
// cancels after commit_timeout_us); finally read the active set back. The
// verdict comes only from that read-back (every value read twice and agreed
// on, no commit left pending), so it describes what the device holds. When
// the read-back fails, the verdict is "not applied" if COMMIT was never
// sent (a device applies nothing without it) and "unknown" once it was.
// A command is repeated every response_timeout_us until it is answered, at
// least command_retries times and for at least silence_tolerance_us: a
// bus outage shorter than that is ridden out.
// Transient failures (timeouts, CRC errors, a device reset) restart the
// transfer up to max_transfers times; refusals (schema, firmware range,
// validator, size) end the push at once with the device's reason.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "deploy/can_transport.h"

namespace ankletune::deploy {

// The node never answered (after every retry).
class NoAnswerError : public std::runtime_error {
 public:
  explicit NoAnswerError(const std::string& message) : std::runtime_error(message) {}
};

struct PushProgress {
  uint32_t bytes_verified = 0;
  uint32_t bytes_total = 0;
  int transfer = 0;  // 1-based attempt
  const char* phase = "";
};

struct CanHostOptions {
  uint8_t node = 1;                         // 1..127
  bool fd = false;                          // CAN FD, 63-byte segments
  int block_segments = 127;                 // most segments per BLOCK_END (<= device's)
  int first_block_segments = 32;            // start length; adapts within [4, block_segments]
  int64_t response_timeout_us = 20'000;     // per command attempt
  int command_retries = 12;                 // attempts per command before giving up
  int64_t silence_tolerance_us = 2'000'000; // ... and silence ridden out before that
  int max_transfers = 6;                    // complete restarts of a push
  int64_t commit_timeout_us = 10'000'000;   // waiting for a safe instant
  uint32_t firmware_min = 0;                // envelope compatibility range
  uint32_t firmware_max = 0xFFFFFFFF;
  std::function<void(const PushProgress&)> progress;

  bool IsValid(std::string* error) const;
};

struct DeviceStatus {
  uint32_t active_crc32 = 0;
  uint32_t active_generation = 0;
  uint32_t previous_crc32 = 0;
  uint32_t previous_generation = 0;
  uint8_t flags = 0;  // kCanReadFlag*
  uint8_t active_slot = 0;
  bool commit_pending() const;
  bool previous_valid() const;
};

enum class PushVerdict {
  kApplied,     // the device's active set is the one pushed
  kNotApplied,  // the device kept the set it had
  kUnknown,     // the device could not be read back after COMMIT
};

struct PushResult {
  PushVerdict verdict = PushVerdict::kUnknown;
  std::string message;          // what happened, for people
  std::string note;             // a trouble the verdict survived (e.g. a lost COMMIT_ACK)
  bool commit_sent = false;     // COMMIT (or ROLLBACK) went out at least once
  uint32_t abort_code = 0;      // last device abort code (0 if none)
  bool refused = false;         // the device refused the set (not retried)
  uint32_t pushed_crc32 = 0;    // the set this push (or rollback) makes active
  uint32_t pushed_generation = 0;
  DeviceStatus before;
  DeviceStatus after;
  bool after_known = false;     // `after` was read back (twice, agreed)
  int transfers = 0;
  uint64_t frames_sent = 0;
  uint64_t frames_received = 0;
  uint64_t segments_sent = 0;
};

class CanHost {
 public:
  // transport must outlive the host. Throws std::invalid_argument on bad options.
  CanHost(CanTransport* transport, const CanHostOptions& options);

  // Throws NoAnswerError.
  DeviceStatus ReadStatus();
  // `image` must end with its seal (controllers::CanImageSealed), as a
  // ParameterBlock does; throws std::invalid_argument otherwise.
  PushResult Push(const std::vector<uint8_t>& image, uint16_t schema_id, uint32_t generation);
  PushResult Rollback();

  uint64_t frames_sent() const { return frames_sent_; }
  uint64_t frames_received() const { return frames_received_; }

 private:
  enum class Outcome { kOk, kRetry, kRefused, kNoAnswer };
  void Send(const CanFrame& frame);
  std::optional<CanFrame> ReceiveResponse(int64_t timeout_us);
  // Sends `request` until a response for which accept() is true arrives.
  std::optional<CanFrame> Exchange(const CanFrame& request,
                                   const std::function<bool(const CanFrame&)>& accept);
  uint32_t ReadValue(uint8_t selector, uint8_t* flags, uint8_t* slot);
  DeviceStatus ReadStatusOnce();
  Outcome Transfer(const std::vector<uint8_t>& stream, uint32_t image_crc, int transfer,
                   PushResult* result);
  Outcome CommitAndWait(bool rollback, uint32_t crc, uint32_t generation, PushResult* result);
  void FinishWithReadBack(uint32_t crc, uint32_t generation, PushResult* result);
  std::string NodeName() const;

  CanTransport* transport_;
  CanHostOptions options_;
  uint8_t token_ = 0;
  bool commit_sent_ = false;
  uint32_t unconfirmed_refusal_ = 0;  // INITIATE-stage refusal seen once
  uint64_t frames_sent_ = 0;
  uint64_t frames_received_ = 0;
};

// "applied" / "not applied" / "unknown".
const char* PushVerdictName(PushVerdict verdict);
// Abort code as "reason (0x05040004)"; a validator code names its fault.
std::string DescribeAbort(uint32_t code);

}  // namespace ankletune::deploy
