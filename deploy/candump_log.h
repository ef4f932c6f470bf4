// candump log files (can-utils `candump -l` / `-L` text format, also what
// python-can's CanutilsLogWriter writes), and the two transports built on
// them: one that records a session while it runs, one that replays it.
//
// One frame a line:
//   (1436509052.249713) can0 123#DEADBEEF        classic, 11-bit id
//   (1436509052.249713) can0 12345678#00         29-bit id (8 hex digits)
//   (1436509052.249713) can0 123#R               remote request
//   (1436509052.249713) can0 123##1DEADBEEF      CAN FD, flags nibble (1 BRS, 2 ESI)
//   (1436509052.249713) can0 20000080#0000000000000000   error frame (CAN_ERR_FLAG)
// An optional trailing " R" / " T" (python-can: received / transmitted) is
// accepted. Parse errors name file:line:column and what was expected.
//
// Replay: the host's frames must match the log's host-side frames in order
// (a divergence is a TransportError naming the line); the device's frames
// (0x580 + node) are handed to Receive() in order; where the log has no
// answer before the host's next frame, Receive() times out as it did live.
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <string>
#include <vector>

#include "deploy/can_transport.h"

namespace ankletune::deploy {

struct CandumpRecord {
  int64_t time_us = 0;  // since the Unix epoch
  std::string iface = "can0";
  CanFrame frame{};
  int line = 0;  // 1-based source line when read
};

std::string FormatCandumpFrame(const CanFrame& frame);  // "123#DEADBEEF"
std::string FormatCandumpLine(const CandumpRecord& record);
// Throws datasets::InputError("<where>:<column>: ...").
CandumpRecord ParseCandumpLine(const std::string& line, const std::string& where);
std::vector<CandumpRecord> ParseCandumpLog(const std::string& text, const std::string& where);
std::vector<CandumpRecord> ReadCandumpLog(const std::filesystem::path& path);
void WriteCandumpLog(const std::filesystem::path& path, const std::vector<CandumpRecord>& records);

// Wraps a transport and keeps every frame sent and received; Save() writes
// them atomically as a candump log (wall-clock start + transport time).
class RecordingTransport final : public CanTransport {
 public:
  RecordingTransport(CanTransport* inner, std::string iface, int64_t start_epoch_us);
  void Send(const CanFrame& frame) override;
  std::optional<CanFrame> Receive(int64_t timeout_us) override;
  int64_t NowUs() override { return inner_->NowUs(); }
  void Save(const std::filesystem::path& path) const { WriteCandumpLog(path, records_); }
  const std::vector<CandumpRecord>& records() const { return records_; }

 private:
  CanTransport* inner_;
  std::string iface_;
  int64_t offset_us_;
  std::vector<CandumpRecord> records_;
};

class ReplayTransport final : public CanTransport {
 public:
  // Frames with id in [0x580 + 1, 0x580 + 127] are the device's.
  ReplayTransport(std::vector<CandumpRecord> records, std::string where);
  void Send(const CanFrame& frame) override;
  std::optional<CanFrame> Receive(int64_t timeout_us) override;
  int64_t NowUs() override { return now_us_; }
  // True when every host frame of the log has been sent.
  bool finished() const;

 private:
  bool IsDevice(const CanFrame& f) const;
  std::vector<CandumpRecord> records_;
  std::string where_;
  size_t next_ = 0;
  std::deque<CanFrame> rx_;
  int64_t now_us_ = 0;
};

}  // namespace ankletune::deploy
