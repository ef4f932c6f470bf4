// Device-side receiver state machine (see can_receiver.h).
#include "controllers/can_receiver.h"

#include "controllers/parameter_block.h"

namespace ankletune::controllers {
namespace {

uint32_t Code(CanAbortCode c) { return static_cast<uint32_t>(c); }

bool FlashFits(const NorFlash* flash) {
  return flash != nullptr && flash->size_bytes() >= kCanSlotsFlashBytes &&
         flash->sector_bytes() > 0 && kCanSlotCapacityBytes % flash->sector_bytes() == 0;
}

// Image offset of a stream position (the envelope comes first).
uint32_t ImageOffset(uint32_t stream_pos) {
  return stream_pos > kCanEnvelopeBytes ? stream_pos - kCanEnvelopeBytes : 0;
}

}  // namespace

CanReceiver::CanReceiver(const CanReceiverConfig& config, CanDeviceHooks* hooks, NorFlash* flash)
    : config_(config),
      hooks_(hooks),
      flash_(flash),
      config_ok_(config.IsValid() && hooks != nullptr && FlashFits(flash)) {
  for (int i = 0; i < 2; ++i) {
    CanSlot& s = slots_[i];
    s.image = config_ok_ ? flash->data() + static_cast<uint32_t>(i) * kCanSlotCapacityBytes : nullptr;
    s.size = 0;
    s.crc32 = 0;
    s.generation = 0;
    s.state = CanSlotState::kEmpty;
  }
}

bool CanReceiver::InstallActive(const uint8_t* image, uint32_t size, uint32_t generation) {
  if (!config_ok_ || size > kCanSlotCapacityBytes || !CanImageSealed(image, size)) return false;
  if (hooks_->ValidateImage(image, size) != 0) return false;
  CanSlot& s = slots_[0];
  if (image != s.image) {
    s.state = CanSlotState::kEmpty;
    if (!EraseSlot(0) || !flash_->Program(0, image, size)) return false;
  }
  s.size = size;
  s.crc32 = CanImageId(s.image, size);
  s.generation = generation;
  s.state = CanSlotState::kActive;
  slots_[1].state = CanSlotState::kEmpty;
  active_ = 0;
  hooks_->ApplyImage(s.image, s.size);
  return true;
}

void CanReceiver::Reset() {
  if (receiving_) Discard();
  pending_slot_ = -1;
  tx_head_ = 0;
  tx_count_ = 0;
}

bool CanReceiver::EraseSlot(int index) {
  const uint32_t base = static_cast<uint32_t>(index) * kCanSlotCapacityBytes;
  for (uint32_t off = 0; off < kCanSlotCapacityBytes; off += flash_->sector_bytes()) {
    if (!flash_->Erase(base + off)) return false;
  }
  return true;
}

uint8_t CanReceiver::BlockSegments() const {
  const uint32_t fit = kCanBlockBufferBytes / segment_bytes_;
  return static_cast<uint8_t>(fit < config_.block_size ? fit : config_.block_size);
}

uint32_t CanReceiver::SegmentCount() const {
  return (total_bytes_ + segment_bytes_ - 1) / segment_bytes_;
}

void CanReceiver::Push(const CanFrame& frame) {
  if (tx_count_ == kCanTxQueueDepth) {
    // Drop the oldest: the newest response describes the current state.
    tx_head_ = (tx_head_ + 1) % kCanTxQueueDepth;
    --tx_count_;
    ++tx_overflows_;
  }
  tx_[(tx_head_ + tx_count_) % kCanTxQueueDepth] = frame;
  ++tx_count_;
}

bool CanReceiver::PopTx(CanFrame* out) {
  if (tx_count_ == 0) return false;
  *out = tx_[tx_head_];
  tx_head_ = (tx_head_ + 1) % kCanTxQueueDepth;
  --tx_count_;
  return true;
}

void CanReceiver::Abort(uint32_t code) {
  Push(MakeAbort(kCanResponseIdBase + config_.node_id, fd_, code, request_cs_, request_token_));
}

void CanReceiver::Discard() {
  receiving_ = false;
  CanSlot& staging = slots_[1 - active_];
  if (staging.state == CanSlotState::kReceiving) staging.state = CanSlotState::kEmpty;
}

void CanReceiver::HandleFrame(const CanFrame& frame, uint32_t now_ms) {
  if (!config_ok_) return;
  if ((frame.flags & (kCanFlagError | kCanFlagRemote | kCanFlagExtended)) != 0) return;
  if (frame.id == kCanCommandIdBase + config_.node_id) {
    HandleCommand(frame, now_ms);
  } else if (frame.id == kCanSegmentIdBase + config_.node_id) {
    HandleSegment(frame, now_ms);
  }
}

void CanReceiver::HandleCommand(const CanFrame& frame, uint32_t now_ms) {
  fd_ = (frame.flags & kCanFlagFd) != 0;
  request_cs_ = frame.data[0];
  request_token_ = 0;
  if (request_cs_ == static_cast<uint8_t>(CanCommand::kInitiate)) request_token_ = frame.data[3];
  if (request_cs_ == static_cast<uint8_t>(CanCommand::kBlockEnd) ||
      request_cs_ == static_cast<uint8_t>(CanCommand::kEnd)) {
    request_token_ = frame.data[1];
  }
  if (frame.len < 8) {
    Abort(Code(CanAbortCode::kBadCommand));
    return;
  }
  const uint8_t* d = frame.data;
  const uint32_t value = GetU32(d + 4);
  switch (static_cast<CanCommand>(d[0])) {
    case CanCommand::kInitiate:
      OnInitiate(frame, now_ms);
      return;
    case CanCommand::kBlockEnd:
      OnBlockEnd(frame, now_ms);
      return;
    case CanCommand::kEnd:
      if (receiving_ && d[1] == token_) last_activity_ms_ = now_ms;
      OnEnd(frame);
      return;
    case CanCommand::kCommit:
      OnCommit(value, false);
      return;
    case CanCommand::kRollback:
      OnCommit(value, true);
      return;
    case CanCommand::kRead:
      OnRead(frame);
      return;
    case CanCommand::kAbort:
      // A host abort cancels the transfer and any pending commit; no answer
      // (as in CANopen).
      if (receiving_) Discard();
      pending_slot_ = -1;
      return;
    default:
      Abort(Code(CanAbortCode::kBadCommand));
      return;
  }
}

void CanReceiver::OnInitiate(const CanFrame& frame, uint32_t now_ms) {
  const uint8_t* d = frame.data;
  const uint8_t expected_segment = fd_ ? kCanFdSegmentBytes : kCanClassicSegmentBytes;
  const uint32_t total = GetU32(d + 4);
  if (d[1] != kCanProtocolVersion) {
    Abort(Code(CanAbortCode::kProtocolVersion));
    return;
  }
  if (d[2] != expected_segment) {
    Abort(Code(CanAbortCode::kBadBlockSize));
    return;
  }
  if (receiving_ && d[3] == token_ && total == total_bytes_) {
    // A repeated INITIATE of the running transfer (its answer was lost, or
    // it arrived late) is answered again without restarting.
    last_activity_ms_ = now_ms;
    Push(MakeInitiateAck(config_.node_id, fd_, token_, config_.block_size,
                         kCanSlotCapacityBytes + kCanEnvelopeBytes));
    return;
  }
  if (total < kCanEnvelopeBytes) {
    Abort(Code(CanAbortCode::kLengthMismatch));
    return;
  }
  if (total - kCanEnvelopeBytes > kCanSlotCapacityBytes ||
      (total + expected_segment - 1) / expected_segment > kCanMaxSegments) {
    Abort(Code(CanAbortCode::kTooLarge));
    return;
  }
  if (receiving_) Discard();
  // The staging slot is about to be overwritten: a commit waiting for it, or
  // a rollback to it, no longer refers to the same bytes.
  pending_slot_ = -1;
  CanSlot& staging = slots_[1 - active_];
  staging.state = CanSlotState::kEmpty;
  staging.size = 0;
  if (!EraseSlot(1 - active_)) {
    Abort(Code(CanAbortCode::kStorageFailed));
    return;
  }
  staging.state = CanSlotState::kReceiving;
  receiving_ = true;
  envelope_checked_ = false;
  token_ = d[3];
  segment_bytes_ = expected_segment;
  total_bytes_ = total;
  received_bytes_ = 0;
  running_crc_ = 0;
  checkpoint_bytes_ = 0;
  checkpoint_crc_ = 0;
  last_activity_ms_ = now_ms;
  Push(MakeInitiateAck(config_.node_id, fd_, token_, BlockSegments(),
                       kCanSlotCapacityBytes + kCanEnvelopeBytes));
}

void CanReceiver::SendBlockAck() {
  Push(MakeBlockAck(config_.node_id, fd_, token_,
                    static_cast<uint16_t>((received_bytes_ + segment_bytes_ - 1) / segment_bytes_),
                    running_crc_));
}

void CanReceiver::CheckEnvelope() {
  envelope_checked_ = true;
  uint32_t code = Code(DecodeEnvelope(envelope_bytes_, &envelope_));
  if (code == 0 && envelope_.schema_id != config_.schema_id) {
    code = Code(CanAbortCode::kSchemaMismatch);
  }
  if (code == 0 && (config_.firmware_version < envelope_.firmware_min ||
                    config_.firmware_version > envelope_.firmware_max)) {
    code = Code(CanAbortCode::kFirmwareIncompatible);
  }
  if (code == 0 && envelope_.image_length != total_bytes_ - kCanEnvelopeBytes) {
    code = Code(CanAbortCode::kLengthMismatch);
  }
  if (code != 0) {
    Discard();
    Abort(code);
  }
}

void CanReceiver::HandleSegment(const CanFrame& frame, uint32_t now_ms) {
  if (!receiving_ || frame.len < 1 || received_bytes_ >= total_bytes_) return;
  const uint8_t seq = frame.data[0] & 0x7F;
  const bool last = (frame.data[0] & kCanSeqLastFlag) != 0;
  const uint32_t segments = SegmentCount();
  const uint32_t index = received_bytes_ / segment_bytes_;
  // Only the next segment in order is taken; anything else (a loss before
  // it, a duplicate, a late frame) is ignored and the block's BLOCK_ACK
  // tells the host where to resume.
  if (index >= segments || seq != CanSegmentSeq(index)) return;
  const uint32_t left = total_bytes_ - received_bytes_;
  const uint32_t count = left < segment_bytes_ ? left : segment_bytes_;
  if (frame.len < 1 + count || last != (index + 1 == segments)) return;
  // A block longer than the one advertised does not fit the buffer: the
  // segment is not taken (BLOCK_ACK says where to resume).
  const uint32_t block_start = ImageOffset(checkpoint_bytes_);
  if (ImageOffset(received_bytes_ + count) - block_start > kCanBlockBufferBytes) return;
  for (uint32_t i = 0; i < count; ++i) {
    const uint32_t pos = received_bytes_ + i;
    if (pos < kCanEnvelopeBytes) {
      envelope_bytes_[pos] = frame.data[1 + i];
    } else {
      block_[pos - kCanEnvelopeBytes - block_start] = frame.data[1 + i];
    }
  }
  running_crc_ = Crc32Update(running_crc_, frame.data + 1, count);
  received_bytes_ += count;
  last_activity_ms_ = now_ms;
}

void CanReceiver::OnBlockEnd(const CanFrame& frame, uint32_t now_ms) {
  const uint8_t* d = frame.data;
  if (!receiving_ || d[1] != token_) {
    Abort(Code(CanAbortCode::kNoTransfer));
    return;
  }
  last_activity_ms_ = now_ms;
  const uint32_t end = static_cast<uint32_t>(d[2]) | (static_cast<uint32_t>(d[3]) << 8);
  const uint32_t crc = GetU32(d + 4);
  const uint32_t index = (received_bytes_ + segment_bytes_ - 1) / segment_bytes_;
  if (index == end) {
    if (running_crc_ == crc) {
      // Verified: the block goes to the flash (erased at INITIATE).
      const uint32_t start = ImageOffset(checkpoint_bytes_);
      const uint32_t end_offset = ImageOffset(received_bytes_);
      const uint32_t base = static_cast<uint32_t>(1 - active_) * kCanSlotCapacityBytes;
      if (end_offset > start && !flash_->Program(base + start, block_, end_offset - start)) {
        Discard();
        Abort(Code(CanAbortCode::kStorageFailed));
        return;
      }
      checkpoint_bytes_ = received_bytes_;
      checkpoint_crc_ = running_crc_;
      if (!envelope_checked_ && checkpoint_bytes_ >= kCanEnvelopeBytes) {
        CheckEnvelope();
        if (!receiving_) return;
      }
    } else {
      // Some byte since the last verified block is wrong: go back there.
      received_bytes_ = checkpoint_bytes_;
      running_crc_ = checkpoint_crc_;
    }
  }
  SendBlockAck();
}

void CanReceiver::OnEnd(const CanFrame& frame) {
  const uint32_t crc = GetU32(frame.data + 4);
  const int staging_index = 1 - active_;
  CanSlot& staging = slots_[staging_index];
  if (!receiving_ || frame.data[1] != token_) {
    // A repeated END (its answer was lost) finds the image already staged.
    if (staging.state == CanSlotState::kStaged && staging.crc32 == crc) {
      Push(MakeEndAck(config_.node_id, fd_, static_cast<uint8_t>(staging_index), crc));
    } else {
      Abort(Code(CanAbortCode::kNoTransfer));
    }
    return;
  }
  if (received_bytes_ < total_bytes_ || checkpoint_bytes_ < total_bytes_) {
    // Not everything verified yet: tell the host where the stream stands.
    SendBlockAck();
    return;
  }
  const uint32_t size = envelope_.image_length;
  const uint32_t actual = CanImageId(staging.image, size);
  receiving_ = false;
  if (!CanImageSealed(staging.image, size) || actual != envelope_.image_crc32 || actual != crc) {
    staging.state = CanSlotState::kEmpty;
    Abort(Code(CanAbortCode::kCrcMismatch));
    return;
  }
  const uint32_t verdict = hooks_->ValidateImage(staging.image, size);
  if (verdict != 0) {
    staging.state = CanSlotState::kEmpty;
    Abort(verdict);
    return;
  }
  staging.size = size;
  staging.crc32 = actual;
  staging.generation = envelope_.generation;
  staging.state = CanSlotState::kStaged;
  Push(MakeEndAck(config_.node_id, fd_, static_cast<uint8_t>(staging_index), actual));
}

bool CanReceiver::TryActivatePending() {
  if (pending_slot_ < 0 || !hooks_->IsSafeInstant()) return false;
  CanSlot& target = slots_[pending_slot_];
  pending_slot_ = -1;
  // Storage may have decayed since staging: check again before use.
  if (!CanImageSealed(target.image, target.size) || CanImageId(target.image, target.size) != target.crc32 ||
      hooks_->ValidateImage(target.image, target.size) != 0) {
    target.state = CanSlotState::kEmpty;
    return false;
  }
  slots_[active_].state = CanSlotState::kPrevious;
  target.state = CanSlotState::kActive;
  active_ = static_cast<int>(&target - slots_);
  hooks_->ApplyImage(target.image, target.size);
  return true;
}

void CanReceiver::OnCommit(uint32_t crc, bool rollback) {
  const int other = 1 - active_;
  const CanSlotState wanted = rollback ? CanSlotState::kPrevious : CanSlotState::kStaged;
  if (pending_slot_ == other && slots_[other].crc32 == crc) {
    Push(MakeCommitAck(config_.node_id, fd_, kCanCommitPending, static_cast<uint8_t>(other),
                       crc));
    return;
  }
  if (!receiving_ && slots_[other].state == wanted && slots_[other].crc32 == crc) {
    pending_slot_ = other;
    const bool applied = TryActivatePending();
    Push(MakeCommitAck(config_.node_id, fd_, applied ? kCanCommitApplied : kCanCommitPending,
                       static_cast<uint8_t>(other), crc));
    return;
  }
  if (slots_[active_].state == CanSlotState::kActive && slots_[active_].crc32 == crc) {
    Push(MakeCommitAck(config_.node_id, fd_, kCanCommitApplied, static_cast<uint8_t>(active_),
                       crc));
    return;
  }
  Abort(Code(rollback ? CanAbortCode::kNoPrevious : CanAbortCode::kNothingStaged));
}

void CanReceiver::OnRead(const CanFrame& frame) {
  const CanSlot& a = slots_[active_];
  const CanSlot& p = slots_[1 - active_];
  const bool previous = p.state == CanSlotState::kPrevious;
  uint8_t flags = 0;
  if (pending_slot_ >= 0) flags |= kCanReadFlagCommitPending;
  if (previous) flags |= kCanReadFlagPreviousValid;
  if (p.state == CanSlotState::kStaged) flags |= kCanReadFlagStaged;
  if (receiving_) flags |= kCanReadFlagReceiving;
  const bool has_active = a.state == CanSlotState::kActive;
  uint32_t value = 0;
  const auto selector = static_cast<CanReadSelector>(frame.data[1]);
  switch (selector) {
    case CanReadSelector::kActiveCrc: value = has_active ? a.crc32 : 0; break;
    case CanReadSelector::kActiveGeneration: value = has_active ? a.generation : 0; break;
    case CanReadSelector::kPreviousCrc: value = previous ? p.crc32 : 0; break;
    case CanReadSelector::kPreviousGeneration: value = previous ? p.generation : 0; break;
    case CanReadSelector::kFirmwareVersion: value = config_.firmware_version; break;
    default:
      Abort(Code(CanAbortCode::kBadCommand));
      return;
  }
  Push(MakeReadAck(config_.node_id, fd_, selector, flags, static_cast<uint8_t>(active_),
                   value));
}

void CanReceiver::Poll(uint32_t now_ms) {
  if (!config_ok_) return;
  if (receiving_ && now_ms - last_activity_ms_ > config_.timeout_ms) {
    request_cs_ = 0;
    request_token_ = token_;
    Discard();
    Abort(Code(CanAbortCode::kTimeout));
  }
  TryActivatePending();
}

}  // namespace ankletune::controllers
