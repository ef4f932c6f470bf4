// A test-side C3D writer: builds tiny C3D files byte by byte, in Intel, DEC
// or MIPS number formats and integer or float storage, so the reader is
// checked against files whose every value the test chose. Written from the
// C3D specification independently of datasets/c3d_reader.cpp (in particular
// the DEC float encoder goes through frexp, the decoder through bit fields).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace ankletune::testing {

enum class C3dProc { kIntel = 84, kDec = 85, kMips = 86 };

class C3dBytes {
 public:
  explicit C3dBytes(C3dProc p) : proc_(p) {}
  std::string bytes;

  void U8(int v) { bytes.push_back(static_cast<char>(static_cast<uint8_t>(v))); }
  void I16(int v) {
    const auto u = static_cast<uint16_t>(static_cast<int16_t>(v));
    if (proc_ == C3dProc::kMips) {
      U8(u >> 8);
      U8(u & 0xff);
    } else {
      U8(u & 0xff);
      U8(u >> 8);
    }
  }
  void F32(float v) {
    if (proc_ == C3dProc::kDec) {
      // VAX F_floating: value = 0.1f x 2^(e-128); word 0 = sign|exp|high.
      uint32_t hi = 0, lo = 0;
      if (v != 0.0f) {
        int e = 0;
        const double m = std::frexp(std::fabs(static_cast<double>(v)), &e);  // [0.5, 1)
        const auto mant = static_cast<uint32_t>(std::llround(std::ldexp(m, 24)));
        const uint32_t frac = mant & 0x7fffffu;
        hi = ((v < 0.0f ? 1u : 0u) << 15) | (static_cast<uint32_t>(e + 128) << 7) | (frac >> 16);
        lo = frac & 0xffffu;
      }
      U8(hi & 0xff);
      U8(hi >> 8);
      U8(lo & 0xff);
      U8(lo >> 8);
      return;
    }
    uint32_t b;
    std::memcpy(&b, &v, 4);
    if (proc_ == C3dProc::kMips) {
      for (int s = 24; s >= 0; s -= 8) U8((b >> s) & 0xff);
    } else {
      for (int s = 0; s <= 24; s += 8) U8((b >> s) & 0xff);
    }
  }
  void Text(const std::string& s) { bytes += s; }
  void PadTo(size_t n) { bytes.resize(n, '\0'); }

 private:
  C3dProc proc_;
};

struct C3dParam {
  int group_id = 1;
  std::string name;
  int type = 2;  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;
  std::vector<double> numbers;
  std::vector<std::string> strings;  // char: padded to dims[0]
  bool locked = false;
  std::string description;
};

struct C3dGroup {
  int id = 1;
  std::string name;
  std::string description;
};

// Builds a whole file: header, parameters (3 blocks), data from block 5.
struct C3dSpec {
  C3dProc proc = C3dProc::kIntel;
  bool float_storage = false;
  float point_scale = 0.1f;  // positive; written negated for float storage
  float rate_hz = 100.0f;
  int first_frame = 1;
  int points = 0;
  int analog_channels = 0;
  int analog_per_frame = 0;
  std::vector<C3dGroup> groups;
  std::vector<C3dParam> params;
  // Per frame: points x {x, y, z, residual word} then analog raw values
  // (samples x channels), in file units (integer counts for int storage).
  std::vector<std::vector<double>> frames;
  int processor_byte_override = -1;

  std::string Build() const {
    C3dBytes b(proc);
    const float scale = float_storage ? -point_scale : point_scale;
    const int n_frames = static_cast<int>(frames.size());
    // Header block (1).
    b.U8(2);
    b.U8(0x50);
    b.I16(points);
    b.I16(analog_channels * analog_per_frame);
    b.I16(first_frame);
    b.I16(first_frame + n_frames - 1);
    b.I16(0);
    b.F32(scale);
    b.I16(5);  // data block
    b.I16(analog_per_frame);
    b.F32(rate_hz);
    b.PadTo(512);
    // Parameter section (blocks 2-4).
    b.U8(1);
    b.U8(0x50);
    b.U8(3);
    b.U8(processor_byte_override >= 0 ? processor_byte_override : static_cast<int>(proc));
    for (const auto& g : groups) {
      b.U8(static_cast<int>(g.name.size()));
      b.U8(-g.id);
      b.Text(g.name);
      b.I16(static_cast<int>(3 + g.description.size()));
      b.U8(static_cast<int>(g.description.size()));
      b.Text(g.description);
    }
    for (size_t k = 0; k < params.size(); ++k) {
      const auto& p = params[k];
      const int n = static_cast<int>(p.name.size());
      b.U8(p.locked ? -n : n);
      b.U8(p.group_id);
      b.Text(p.name);
      size_t count = 1;
      for (int d : p.dims) count *= static_cast<size_t>(d);
      const size_t data_bytes = count * static_cast<size_t>(std::abs(p.type));
      const bool last = k + 1 == params.size();
      b.I16(last ? 0 : static_cast<int>(2 + 2 + p.dims.size() + data_bytes + 1 + p.description.size()));
      b.U8(p.type);
      b.U8(static_cast<int>(p.dims.size()));
      for (int d : p.dims) b.U8(d);
      if (p.type == -1) {
        const size_t len = p.dims.empty() ? 1 : static_cast<size_t>(p.dims[0]);
        std::string all;
        for (const auto& s : p.strings) {
          std::string padded = s;
          padded.resize(len, ' ');
          all += padded;
        }
        all.resize(count, ' ');
        b.Text(all);
      } else {
        for (size_t i = 0; i < count; ++i) {
          const double v = i < p.numbers.size() ? p.numbers[i] : 0.0;
          if (p.type == 1) b.U8(static_cast<int>(v));
          else if (p.type == 2) b.I16(static_cast<int>(v));
          else b.F32(static_cast<float>(v));
        }
      }
      b.U8(static_cast<int>(p.description.size()));
      b.Text(p.description);
    }
    b.PadTo(4 * 512);
    for (const auto& fr : frames) {
      for (double v : fr) {
        if (float_storage) b.F32(static_cast<float>(v));
        else b.I16(static_cast<int>(v));
      }
    }
    b.PadTo(((b.bytes.size() + 511) / 512) * 512);
    return b.bytes;
  }
};

// Convenience for parameters.
inline C3dParam Num(int group, std::string name, int type, std::vector<int> dims,
                    std::vector<double> values) {
  C3dParam p;
  p.group_id = group;
  p.name = std::move(name);
  p.type = type;
  p.dims = std::move(dims);
  p.numbers = std::move(values);
  return p;
}
inline C3dParam Chars(int group, std::string name, int len, std::vector<std::string> values) {
  C3dParam p;
  p.group_id = group;
  p.name = std::move(name);
  p.type = -1;
  p.dims = {len, static_cast<int>(values.size())};
  p.strings = std::move(values);
  return p;
}

}  // namespace ankletune::testing
