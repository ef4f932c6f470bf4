// Device side of the parameter-download protocol (controllers/can_protocol.h,
// docs/can-protocol.md): a receiver state machine that reassembles a stream
// of numbered segments into the inactive one of two slots, verifies every
// block against the host's running CRC-32 (rewinding to the last verified
// block on a mismatch), checks the envelope and the image CRC-32, runs the
// device validator, and activates the staged image only on COMMIT and only
// at a safe instant.
//
// Embedded rules: no heap, no exceptions, bounded buffers (two slots of
// kCanSlotCapacityBytes and a kCanTxQueueDepth transmit queue), bounded
// loops. The firmware calls HandleFrame() for every received frame, Poll()
// from the control loop (it applies a pending commit when the hooks report
// a safe instant and discards a transfer that stalled longer than
// timeout_ms), and drains PopTx() into the CAN controller.
//
// Slots: A/B, in NOR flash (nor_flash.h) given at construction: slot i is
// bytes [i * kCanSlotCapacityBytes, (i + 1) * kCanSlotCapacityBytes) of it.
// The image is received into the slot that is not active; INITIATE erases
// it, so its former content (the previous set) is lost when a transfer
// starts and a rollback is possible only until the next push begins. The
// bytes of the block being received wait in RAM (kCanBlockBufferBytes) and
// are programmed only once BLOCK_END has verified them, so a rewind never
// asks the flash to set a bit back to 1; the device advertises a block size
// that fits that buffer. Reset() (a power cycle) keeps the slots and loses
// the transfer, the pending commit and the transmit queue.
//
// Example (firmware main loop):
//   static CanReceiver rx(config, &hooks, &flash);  // flash: >= kCanSlotsFlashBytes
//   rx.InstallActive(factory_image, sizeof factory_image, 0);
//   on_can_frame: rx.HandleFrame(frame, now_ms);
//   each 1 ms:    rx.Poll(now_ms); while (rx.PopTx(&f)) can_send(f);
#ifndef ANKLETUNE_CONTROLLERS_CAN_RECEIVER_H_
#define ANKLETUNE_CONTROLLERS_CAN_RECEIVER_H_

#include <cstdint>

#include "controllers/can_frame.h"
#include "controllers/can_protocol.h"
#include "controllers/nor_flash.h"

namespace ankletune::controllers {

inline constexpr uint32_t kCanSlotCapacityBytes = 16384;
inline constexpr int kCanTxQueueDepth = 8;
// NOR flash the two slots take.
inline constexpr uint32_t kCanSlotsFlashBytes = 2 * kCanSlotCapacityBytes;
// Bytes of one block held until verified: 288 classic segments (so the
// protocol's 127 fit) or 32 CAN FD segments.
inline constexpr uint32_t kCanBlockBufferBytes = 2016;

// What the receiver asks of the rest of the firmware.
class CanDeviceHooks {
 public:
  // 0 when the image may be staged, else an abort code (for a parameter
  // block: kValidationBase + ParameterFault, or kTooLarge / kLengthMismatch).
  virtual uint32_t ValidateImage(const uint8_t* image, uint32_t size) = 0;
  // True at an instant when parameters may change (standstill or swing).
  virtual bool IsSafeInstant() = 0;
  // Called once when a committed image becomes the active set.
  virtual void ApplyImage(const uint8_t* image, uint32_t size) = 0;

 protected:
  ~CanDeviceHooks() = default;
};

struct CanReceiverConfig {
  uint8_t node_id = 1;               // 1..127
  uint16_t schema_id = 0;            // accepted envelope schema id
  uint32_t firmware_version = 0;     // must lie in the envelope's [min, max]
  uint32_t timeout_ms = 500;         // stalled transfer is discarded after this
  uint8_t block_size = 127;          // most segments per block the host may send

  bool IsValid() const {
    return node_id >= kCanMinNode && node_id <= kCanMaxNode && block_size >= 1 &&
           block_size <= kCanMaxSeq && timeout_ms > 0;
  }
};

enum class CanSlotState : uint8_t {
  kEmpty = 0,
  kReceiving = 1,
  kStaged = 2,    // complete, verified, awaiting COMMIT
  kActive = 3,
  kPrevious = 4,  // was active; ROLLBACK target
};

struct CanSlot {
  const uint8_t* image;  // in the flash (nullptr without valid storage)
  uint32_t size;
  uint32_t crc32;
  uint32_t generation;
  CanSlotState state;
};

class CanReceiver {
 public:
  // hooks and flash must outlive the receiver. An invalid config, or a flash
  // smaller than kCanSlotsFlashBytes or whose sectors do not divide a slot,
  // leaves the receiver ignoring every frame (config_ok() is false).
  CanReceiver(const CanReceiverConfig& config, CanDeviceHooks* hooks, NorFlash* flash);

  // Boot: puts a (factory or stored) image into slot 0 as the active set
  // (erased and programmed unless `image` is slot 0's own bytes). Returns
  // false if it is too large, not sealed (CanImageSealed), the hooks refuse
  // it or the flash fails.
  bool InstallActive(const uint8_t* image, uint32_t size, uint32_t generation);

  void HandleFrame(const CanFrame& frame, uint32_t now_ms);
  void Poll(uint32_t now_ms);
  // Next frame to transmit; false when the queue is empty.
  bool PopTx(CanFrame* out);
  // Power cycle: transfer, pending commit and queue lost; slots kept.
  void Reset();

  bool config_ok() const { return config_ok_; }
  bool receiving() const { return receiving_; }
  bool commit_pending() const { return pending_slot_ >= 0; }
  int active_index() const { return active_; }
  const CanSlot& slot(int i) const { return slots_[i & 1]; }
  const CanSlot& active() const { return slots_[active_]; }
  uint32_t tx_overflows() const { return tx_overflows_; }

 private:
  void HandleCommand(const CanFrame& frame, uint32_t now_ms);
  void HandleSegment(const CanFrame& frame, uint32_t now_ms);
  void OnInitiate(const CanFrame& frame, uint32_t now_ms);
  void OnEnd(const CanFrame& frame);
  void OnCommit(uint32_t crc, bool rollback);
  void OnRead(const CanFrame& frame);
  void OnBlockEnd(const CanFrame& frame, uint32_t now_ms);
  void SendBlockAck();
  void CheckEnvelope();
  void Discard();
  void Abort(uint32_t code);
  void Push(const CanFrame& frame);
  bool TryActivatePending();
  uint32_t SegmentCount() const;
  bool EraseSlot(int index);
  uint8_t BlockSegments() const;

  CanReceiverConfig config_;
  CanDeviceHooks* hooks_;
  NorFlash* flash_;
  bool config_ok_;
  bool fd_ = false;
  uint8_t request_cs_ = 0;     // command being answered (echoed in ABORT)
  uint8_t request_token_ = 0;
  CanSlot slots_[2];
  int active_ = 0;
  int pending_slot_ = -1;  // slot awaiting a safe instant, -1 if none
  // Transfer state.
  bool receiving_ = false;
  bool envelope_checked_ = false;
  uint8_t token_ = 0;
  uint8_t segment_bytes_ = kCanClassicSegmentBytes;
  uint32_t total_bytes_ = 0;
  uint32_t received_bytes_ = 0;
  uint32_t running_crc_ = 0;      // Crc32Update over the received stream bytes
  uint32_t checkpoint_bytes_ = 0;  // end of the last verified block
  uint32_t checkpoint_crc_ = 0;
  uint32_t last_activity_ms_ = 0;
  uint8_t envelope_bytes_[kCanEnvelopeBytes];
  // Image bytes after the last verified block (stream bytes
  // checkpoint_bytes_ .. received_bytes_), programmed at BLOCK_END.
  uint8_t block_[kCanBlockBufferBytes];
  CanEnvelope envelope_{};
  // Transmit ring.
  CanFrame tx_[kCanTxQueueDepth];
  int tx_head_ = 0;
  int tx_count_ = 0;
  uint32_t tx_overflows_ = 0;
};

// The slots' flash in ordinary memory, for host tools and tests (the
// firmware's region is the `.nv_slots` section of its flash instead).
struct CanSlotMemory {
  CanSlotMemory() = default;
  CanSlotMemory(const CanSlotMemory&) = delete;
  CanSlotMemory& operator=(const CanSlotMemory&) = delete;

  alignas(4) uint8_t bytes[kCanSlotsFlashBytes];
  MemoryNorFlash flash{bytes, kCanSlotsFlashBytes, kNorFlashSectorBytes};
};

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_CAN_RECEIVER_H_
