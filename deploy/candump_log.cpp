// candump log format and the record/replay transports (see candump_log.h).
#include "deploy/candump_log.h"

#include <cctype>
#include <cstdio>
#include <sstream>

#include "controllers/can_protocol.h"
#include "datasets/atomic_file.h"
#include "datasets/input_error.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;
using datasets::InputError;
namespace {

constexpr uint32_t kCanErrFlag = 0x20000000u;  // linux/can.h CAN_ERR_FLAG
constexpr uint8_t kFdBrs = 0x01;                // linux/can.h CANFD_BRS
constexpr uint8_t kFdEsi = 0x02;                // CANFD_ESI

int HexDigit(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
  if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
  return -1;
}

[[noreturn]] void Fail(const std::string& where, size_t column, const std::string& what) {
  throw InputError(where + ":" + std::to_string(column + 1) + ": " + what);
}

}  // namespace

std::string FormatCandumpFrame(const CanFrame& f) {
  char buf[16];
  std::string s;
  if ((f.flags & c::kCanFlagError) != 0) {
    std::snprintf(buf, sizeof buf, "%08X#", (f.id & 0x1FFFFFFFu) | kCanErrFlag);
  } else if ((f.flags & c::kCanFlagExtended) != 0) {
    std::snprintf(buf, sizeof buf, "%08X#", f.id & 0x1FFFFFFFu);
  } else {
    std::snprintf(buf, sizeof buf, "%03X#", f.id & 0x7FFu);
  }
  s = buf;
  if ((f.flags & c::kCanFlagRemote) != 0) return s + "R";
  if ((f.flags & c::kCanFlagFd) != 0) {
    uint8_t flags = 0;
    if ((f.flags & c::kCanFlagBrs) != 0) flags |= kFdBrs;
    if ((f.flags & c::kCanFlagEsi) != 0) flags |= kFdEsi;
    std::snprintf(buf, sizeof buf, "#%X", flags);
    s += buf;
  }
  for (int i = 0; i < f.len; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[i]);
    s += buf;
  }
  return s;
}

std::string FormatCandumpLine(const CandumpRecord& r) {
  char ts[48];
  std::snprintf(ts, sizeof ts, "(%lld.%06lld) ", static_cast<long long>(r.time_us / 1000000),
                static_cast<long long>(r.time_us % 1000000));
  return ts + r.iface + " " + FormatCandumpFrame(r.frame);
}

CandumpRecord ParseCandumpLine(const std::string& line, const std::string& where) {
  CandumpRecord r;
  size_t i = 0;
  auto skip_space = [&] {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
  };
  skip_space();
  if (i >= line.size() || line[i] != '(') Fail(where, i, "expected '(' and a timestamp");
  const size_t close = line.find(')', i);
  if (close == std::string::npos) Fail(where, i, "timestamp not closed with ')'");
  {
    const std::string ts = line.substr(i + 1, close - i - 1);
    const size_t dot = ts.find('.');
    if (dot == std::string::npos || dot == 0) Fail(where, i + 1, "timestamp '" + ts + "', expected seconds.microseconds");
    int64_t sec = 0;
    for (size_t k = 0; k < dot; ++k) {
      if (!std::isdigit(static_cast<unsigned char>(ts[k]))) Fail(where, i + 1 + k, "timestamp '" + ts + "' is not a number");
      sec = sec * 10 + (ts[k] - '0');
    }
    int64_t frac = 0;
    int digits = 0;
    for (size_t k = dot + 1; k < ts.size(); ++k) {
      if (!std::isdigit(static_cast<unsigned char>(ts[k]))) Fail(where, i + 1 + k, "timestamp '" + ts + "' is not a number");
      if (digits < 6) {
        frac = frac * 10 + (ts[k] - '0');
        ++digits;
      }
    }
    while (digits < 6) {
      frac *= 10;
      ++digits;
    }
    r.time_us = sec * 1000000 + frac;
  }
  i = close + 1;
  skip_space();
  const size_t iface_start = i;
  while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
  r.iface = line.substr(iface_start, i - iface_start);
  if (r.iface.empty()) Fail(where, iface_start, "expected an interface name");
  skip_space();
  const size_t frame_start = i;
  while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
  const std::string frame = line.substr(frame_start, i - frame_start);
  skip_space();
  if (i < line.size() && line[i] != '\r') {
    const std::string dir = line.substr(i);
    if (dir != "R" && dir != "T" && dir != "R\r" && dir != "T\r") {
      Fail(where, i, "unexpected '" + dir + "' after the frame (only R or T may follow)");
    }
  }
  const size_t hash = frame.find('#');
  if (hash == std::string::npos) Fail(where, frame_start, "frame '" + frame + "' has no '#'");
  const std::string id = frame.substr(0, hash);
  if (id.size() != 3 && id.size() != 8) {
    Fail(where, frame_start, "identifier '" + id + "': expected 3 (standard) or 8 (extended) hex digits");
  }
  uint32_t value = 0;
  for (size_t k = 0; k < id.size(); ++k) {
    const int d = HexDigit(id[k]);
    if (d < 0) Fail(where, frame_start + k, "identifier '" + id + "' is not hexadecimal");
    value = (value << 4) | static_cast<uint32_t>(d);
  }
  CanFrame& f = r.frame;
  f = CanFrame{};
  if (id.size() == 8) {
    if ((value & kCanErrFlag) != 0) {
      f.flags |= c::kCanFlagError;
    } else {
      f.flags |= c::kCanFlagExtended;
    }
    f.id = value & 0x1FFFFFFFu;
  } else {
    if (value > 0x7FF) Fail(where, frame_start, "standard identifier " + id + " > 7FF");
    f.id = value;
  }
  size_t k = hash + 1;
  bool fd = false;
  if (k < frame.size() && frame[k] == '#') {
    fd = true;
    f.flags |= c::kCanFlagFd;
    ++k;
    const int flags = k < frame.size() ? HexDigit(frame[k]) : -1;
    if (flags < 0) Fail(where, frame_start + k, "CAN FD frame needs a flags digit after '##'");
    if ((flags & kFdBrs) != 0) f.flags |= c::kCanFlagBrs;
    if ((flags & kFdEsi) != 0) f.flags |= c::kCanFlagEsi;
    ++k;
  } else if (k < frame.size() && (frame[k] == 'R' || frame[k] == 'r')) {
    f.flags |= c::kCanFlagRemote;
    f.len = 0;
    if (k + 1 < frame.size()) {
      const int d = HexDigit(frame[k + 1]);
      if (d < 0 || d > 8) Fail(where, frame_start + k + 1, "remote frame length must be 0..8");
      f.len = static_cast<uint8_t>(d);
    }
    return r;
  }
  const size_t hex = frame.size() - k;
  if (hex % 2 != 0) Fail(where, frame_start + k, "odd number of data hex digits");
  const size_t n = hex / 2;
  if (n > c::kCanFdMaxBytes || !c::IsValidCanLength(static_cast<uint8_t>(n), fd)) {
    Fail(where, frame_start + k,
         std::to_string(n) + " data bytes: not a valid " + (fd ? "CAN FD" : "classic CAN") +
             " length");
  }
  for (size_t b = 0; b < n; ++b) {
    const int hi = HexDigit(frame[k + 2 * b]);
    const int lo = HexDigit(frame[k + 2 * b + 1]);
    if (hi < 0 || lo < 0) Fail(where, frame_start + k + 2 * b, "data is not hexadecimal");
    f.data[b] = static_cast<uint8_t>(hi * 16 + lo);
  }
  f.len = static_cast<uint8_t>(n);
  return r;
}

std::vector<CandumpRecord> ParseCandumpLog(const std::string& text, const std::string& where) {
  std::vector<CandumpRecord> out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    CandumpRecord r = ParseCandumpLine(line, where + ":" + std::to_string(number));
    r.line = number;
    out.push_back(r);
  }
  return out;
}

std::vector<CandumpRecord> ReadCandumpLog(const std::filesystem::path& path) {
  return ParseCandumpLog(datasets::ReadFile(path), path.string());
}

void WriteCandumpLog(const std::filesystem::path& path, const std::vector<CandumpRecord>& records) {
  std::string text;
  for (const CandumpRecord& r : records) text += FormatCandumpLine(r) + "\n";
  datasets::WriteFileAtomic(path, text);
}

RecordingTransport::RecordingTransport(CanTransport* inner, std::string iface,
                                       int64_t start_epoch_us)
    : inner_(inner), iface_(std::move(iface)), offset_us_(start_epoch_us - inner->NowUs()) {}

void RecordingTransport::Send(const CanFrame& frame) {
  inner_->Send(frame);
  records_.push_back({inner_->NowUs() + offset_us_, iface_, frame, 0});
}

std::optional<CanFrame> RecordingTransport::Receive(int64_t timeout_us) {
  std::optional<CanFrame> f = inner_->Receive(timeout_us);
  if (f) records_.push_back({inner_->NowUs() + offset_us_, iface_, *f, 0});
  return f;
}

ReplayTransport::ReplayTransport(std::vector<CandumpRecord> records, std::string where)
    : records_(std::move(records)), where_(std::move(where)) {
  // The host's clock starts at 0 as it did live (its timeouts are relative).
}

bool ReplayTransport::IsDevice(const CanFrame& f) const {
  return (f.flags & (c::kCanFlagExtended | c::kCanFlagError)) == 0 &&
         f.id > c::kCanResponseIdBase && f.id <= c::kCanResponseIdBase + c::kCanMaxNode;
}

void ReplayTransport::Send(const CanFrame& frame) {
  // Answers logged before this frame were received before it was sent.
  while (next_ < records_.size() && IsDevice(records_[next_].frame)) {
    rx_.push_back(records_[next_++].frame);
  }
  if (next_ >= records_.size()) {
    throw TransportError(where_ + ": replay ended, but the host sent " + FormatCandumpFrame(frame));
  }
  const CandumpRecord& expected = records_[next_];
  if (FormatCandumpFrame(expected.frame) != FormatCandumpFrame(frame)) {
    throw TransportError(where_ + ":" + std::to_string(expected.line) + ": replay diverged: log has " +
                         FormatCandumpFrame(expected.frame) + ", the host sent " +
                         FormatCandumpFrame(frame));
  }
  ++next_;
}

std::optional<CanFrame> ReplayTransport::Receive(int64_t timeout_us) {
  if (rx_.empty() && next_ < records_.size() && IsDevice(records_[next_].frame)) {
    rx_.push_back(records_[next_++].frame);
  }
  if (!rx_.empty()) {
    CanFrame f = rx_.front();
    rx_.pop_front();
    return f;
  }
  now_us_ += timeout_us;  // live, nothing came within the timeout here
  return std::nullopt;
}

bool ReplayTransport::finished() const {
  for (size_t i = next_; i < records_.size(); ++i) {
    if (!IsDevice(records_[i].frame)) return false;
  }
  return true;
}

}  // namespace ankletune::deploy
