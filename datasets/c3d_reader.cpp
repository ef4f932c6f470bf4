#include "datasets/c3d_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "datasets/number_rule.h"
#include "datasets/units.h"

namespace ankletune::datasets::c3d {
namespace {

constexpr size_t kBlockBytes = 512;
constexpr int kProcessorBase = 83;  // the spec stores 83 + {1, 2, 3}

// Byte-order and float-format aware access to the file's bytes.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& name)
      : bytes_(bytes), name_(name) {}

  void set_processor(Processor p) { processor_ = p; }
  Processor processor() const { return processor_; }
  size_t size() const { return bytes_.size(); }
  const std::string& name() const { return name_; }

  uint8_t U8(size_t at) const { return static_cast<uint8_t>(bytes_[at]); }
  int8_t I8(size_t at) const { return static_cast<int8_t>(bytes_[at]); }

  uint16_t U16(size_t at) const {
    const uint16_t a = U8(at), b = U8(at + 1);
    return processor_ == Processor::kMips ? static_cast<uint16_t>((a << 8) | b)
                                          : static_cast<uint16_t>(a | (b << 8));
  }
  int16_t I16(size_t at) const { return static_cast<int16_t>(U16(at)); }

  float F32(size_t at) const {
    const uint32_t b0 = U8(at), b1 = U8(at + 1), b2 = U8(at + 2), b3 = U8(at + 3);
    switch (processor_) {
      case Processor::kIntel: return BitsToFloat(b0 | (b1 << 8) | (b2 << 16) | (b3 << 24));
      case Processor::kMips: return BitsToFloat(b3 | (b2 << 8) | (b1 << 16) | (b0 << 24));
      case Processor::kDec: return DecToFloat(b0, b1, b2, b3);
    }
    return 0.0f;
  }

  std::string Text(size_t at, size_t n) const { return std::string(bytes_.substr(at, n)); }

  [[noreturn]] void Fail(size_t at, const std::string& what) const {
    throw InputError(name_ + ": byte " + std::to_string(at) + ": " + what);
  }

 private:
  static float BitsToFloat(uint32_t bits) {
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }

  // DEC (VAX F_floating): two little-endian 16-bit words, the first holding
  // sign, 8-bit exponent (bias 128) and the high mantissa bits; the mantissa
  // is 0.1fff... (hidden bit at 2^-1), so value = 0.1f x 2^(e - 128).
  static float DecToFloat(uint32_t b0, uint32_t b1, uint32_t b2, uint32_t b3) {
    const uint32_t hi = b0 | (b1 << 8);
    const uint32_t lo = b2 | (b3 << 8);
    const int exponent = static_cast<int>((hi >> 7) & 0xff);
    if (exponent == 0) return 0.0f;  // true zero (a reserved operand reads 0)
    const uint32_t mantissa = ((hi & 0x7f) << 16) | lo | 0x800000u;
    const double value = std::ldexp(static_cast<double>(mantissa), exponent - 128 - 24);
    return static_cast<float>((hi & 0x8000) ? -value : value);
  }

  std::string_view bytes_;
  std::string name_;
  Processor processor_ = Processor::kIntel;
};

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0' || s.back() == '\t' ||
                        s.back() == '\r' || s.back() == '\n')) {
    s.pop_back();
  }
  size_t i = 0;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\0')) ++i;
  return s.substr(i);
}

bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::toupper(static_cast<unsigned char>(a[i])) !=
        std::toupper(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// Walks the parameter section: entries until a zero name length or a zero
// offset to the next entry, never past the section's last block.
std::vector<Group> ParseParameters(const Reader& r, size_t start, size_t end) {
  std::vector<Group> groups;
  std::vector<Parameter> orphans;  // parameters listed before their group
  std::vector<int> orphan_ids;
  size_t at = start + 4;
  while (at + 2 <= end) {
    const int8_t raw_len = r.I8(at);
    const int8_t id = r.I8(at + 1);
    if (raw_len == 0 || id == 0) break;
    const bool locked = raw_len < 0;
    const size_t name_len = static_cast<size_t>(locked ? -raw_len : raw_len);
    const size_t entry = at;
    if (at + 2 + name_len + 2 > end) {
      r.Fail(entry, "parameter entry runs past the end of the parameter section (ends at byte " +
                        std::to_string(end) + ")");
    }
    const std::string name = Upper(Trim(r.Text(at + 2, name_len)));
    const size_t offset_at = at + 2 + name_len;
    const int16_t next = r.I16(offset_at);
    size_t p = offset_at + 2;
    auto need = [&](size_t n, const std::string& what) {
      if (p + n > end) {
        r.Fail(entry, what + ": data runs past the end of the parameter section (ends at byte " +
                          std::to_string(end) + ")");
      }
    };
    if (id < 0) {
      Group g;
      g.id = -id;
      g.name = name;
      g.locked = locked;
      need(1, "group " + name);
      const size_t desc_len = r.U8(p);
      need(1 + desc_len, "group " + name);
      g.description = Trim(r.Text(p + 1, desc_len));
      groups.push_back(std::move(g));
    } else {
      Parameter prm;
      prm.name = name;
      prm.locked = locked;
      prm.file_offset = entry;
      const std::string label = "parameter #" + std::to_string(id) + ":" + name;
      need(2, label);
      const int type = r.I8(p);
      if (type != -1 && type != 1 && type != 2 && type != 4) {
        r.Fail(p, label + ": unknown data type " + std::to_string(type) +
                      " (expected -1 char, 1 byte, 2 int16, 4 float)");
      }
      prm.type = static_cast<DataType>(type);
      const size_t ndim = r.U8(p + 1);
      p += 2;
      need(ndim, label);
      for (size_t d = 0; d < ndim; ++d) prm.dimensions.push_back(r.U8(p + d));
      p += ndim;
      const size_t count = prm.element_count();
      const size_t elem = static_cast<size_t>(std::abs(type));
      need(count * elem, label);
      if (prm.type == DataType::kChar) {
        const size_t len = prm.dimensions.empty() ? 1 : static_cast<size_t>(prm.dimensions[0]);
        const size_t n_strings = len == 0 ? 0 : count / len;
        for (size_t s = 0; s < n_strings; ++s) prm.strings.push_back(Trim(r.Text(p + s * len, len)));
      } else {
        prm.numbers.reserve(count);
        for (size_t i = 0; i < count; ++i) {
          const size_t q = p + i * elem;
          if (prm.type == DataType::kByte) prm.numbers.push_back(r.I8(q));
          else if (prm.type == DataType::kInt16) prm.numbers.push_back(r.I16(q));
          else prm.numbers.push_back(static_cast<double>(r.F32(q)));
        }
      }
      p += count * elem;
      need(1, label);
      const size_t desc_len = r.U8(p);
      need(1 + desc_len, label);
      prm.description = Trim(r.Text(p + 1, desc_len));
      orphans.push_back(std::move(prm));
      orphan_ids.push_back(id);
    }
    if (next == 0) break;
    if (next < 0) r.Fail(offset_at, "entry " + name + ": negative offset to the next entry");
    at = offset_at + static_cast<size_t>(next);
  }
  for (size_t i = 0; i < orphans.size(); ++i) {
    auto g = std::find_if(groups.begin(), groups.end(),
                          [&](const Group& x) { return x.id == orphan_ids[i]; });
    if (g == groups.end()) {
      // A parameter whose group is missing is kept under a numbered group so
      // nothing is silently lost.
      Group ng;
      ng.id = orphan_ids[i];
      ng.name = "GROUP" + std::to_string(orphan_ids[i]);
      groups.push_back(std::move(ng));
      g = groups.end() - 1;
    }
    orphans[i].group = g->name;
    g->parameters.push_back(std::move(orphans[i]));
  }
  return groups;
}

// Labels split over LABELS, LABELS2, LABELS3, ... (more than 255 points).
std::vector<std::string> CollectLabels(const File& f, const std::string& group, size_t count) {
  std::vector<std::string> labels;
  for (int k = 1; labels.size() < count; ++k) {
    const std::string name = k == 1 ? "LABELS" : "LABELS" + std::to_string(k);
    const Parameter* p = f.Find(group, name);
    if (!p) break;
    for (const auto& s : p->strings) {
      if (labels.size() < count) labels.push_back(s);
    }
  }
  return labels;
}

double NumberOr(const File& f, const char* group, const char* name, double fallback) {
  const Parameter* p = f.Find(group, name);
  return p && !p->numbers.empty() ? p->numbers[0] : fallback;
}

}  // namespace

const char* ToString(Processor processor) {
  switch (processor) {
    case Processor::kIntel: return "Intel";
    case Processor::kDec: return "DEC";
    case Processor::kMips: return "MIPS";
  }
  return "unknown";
}

size_t Parameter::element_count() const {
  size_t n = 1;
  for (int d : dimensions) n *= static_cast<size_t>(d);
  return n;
}

double Parameter::AsUnsigned(size_t i) const {
  const double v = numbers.at(i);
  return (type == DataType::kInt16 && v < 0) ? v + 65536.0 : v;
}

const Group* File::FindGroup(std::string_view group) const {
  for (const auto& g : groups) {
    if (EqualsNoCase(g.name, group)) return &g;
  }
  return nullptr;
}

const Parameter* File::Find(std::string_view group, std::string_view name) const {
  const Group* g = FindGroup(group);
  if (!g) return nullptr;
  for (const auto& p : g->parameters) {
    if (EqualsNoCase(p.name, name)) return &p;
  }
  return nullptr;
}

int File::PointIndex(std::string_view label) const {
  for (size_t i = 0; i < point_labels.size(); ++i) {
    if (point_labels[i] == label) return static_cast<int>(i);
  }
  int found = -1;
  for (size_t i = 0; i < point_labels.size(); ++i) {
    const std::string_view l = point_labels[i];
    const size_t colon = l.find(':');
    if (colon == std::string_view::npos || l.substr(colon + 1) != label) continue;
    if (found >= 0) return -1;  // two subjects: ambiguous
    found = static_cast<int>(i);
  }
  return found;
}

int File::AnalogIndex(std::string_view label) const {
  for (size_t i = 0; i < analog_labels.size(); ++i) {
    if (analog_labels[i] == label) return static_cast<int>(i);
  }
  return -1;
}

File ParseC3d(std::string_view bytes, const std::string& name) {
  Reader r(bytes, name);
  File f;
  f.path = name;
  if (bytes.size() < kBlockBytes) {
    r.Fail(bytes.size(), "truncated: the header needs 512 bytes, the file has " +
                             std::to_string(bytes.size()));
  }
  if (r.U8(1) != 0x50) {
    r.Fail(1, "not a C3D file: header byte 2 is " + std::to_string(r.U8(1)) + ", expected 80 (0x50)");
  }
  f.header.parameter_block = r.U8(0);
  if (f.header.parameter_block < 2) {
    r.Fail(0, "parameter section at block " + std::to_string(f.header.parameter_block) +
                  ", expected >= 2");
  }
  const size_t param_start = (static_cast<size_t>(f.header.parameter_block) - 1) * kBlockBytes;
  if (param_start + 4 > bytes.size()) {
    r.Fail(param_start, "truncated: the parameter section starts past the end of the file (" +
                            std::to_string(bytes.size()) + " bytes)");
  }
  const int proc = r.U8(param_start + 3) - kProcessorBase;
  if (proc < 1 || proc > 3) {
    r.Fail(param_start + 3, "unknown processor type " + std::to_string(r.U8(param_start + 3)) +
                                " (expected 84 Intel, 85 DEC or 86 MIPS)");
  }
  f.processor = static_cast<Processor>(kProcessorBase + proc);
  r.set_processor(f.processor);

  Header& h = f.header;
  h.point_count = r.U16(2);
  h.analog_per_frame_total = r.U16(4);
  h.first_frame = r.U16(6);
  h.last_frame = r.U16(8);
  h.max_interpolation_gap = r.U16(10);
  h.scale = r.F32(12);
  h.data_block = r.U16(16);
  h.analog_samples_per_frame = r.U16(18);
  h.frame_rate_hz = r.F32(20);

  const size_t n_param_blocks = r.U8(param_start + 2);
  size_t param_end = param_start + std::max<size_t>(n_param_blocks, 1) * kBlockBytes;
  if (param_end > bytes.size()) {
    r.Fail(param_start + 2, "truncated: the parameter section claims " +
                                std::to_string(n_param_blocks) + " blocks (to byte " +
                                std::to_string(param_end) + ") but the file has " +
                                std::to_string(bytes.size()) + " bytes");
  }
  f.groups = ParseParameters(r, param_start, param_end);

  // --- 3-D points -----------------------------------------------------------
  const Parameter* used = f.Find("POINT", "USED");
  const size_t n_points = used && !used->numbers.empty()
                              ? static_cast<size_t>(used->AsUnsigned(0))
                              : static_cast<size_t>(h.point_count);
  if (n_points > 0) {
    if (!f.Find("POINT", "LABELS")) {
      r.Fail(param_start, "missing parameter POINT:LABELS (POINT:USED = " +
                              std::to_string(n_points) + ")");
    }
    f.point_labels = CollectLabels(f, "POINT", n_points);
    for (size_t i = f.point_labels.size(); i < n_points; ++i) {
      f.point_labels.push_back("uname*" + std::to_string(i + 1));  // spec's default name
    }
  }
  const double scale = NumberOr(f, "POINT", "SCALE", h.scale);
  f.float_storage = scale < 0.0;
  f.point_rate_hz = NumberOr(f, "POINT", "RATE", h.frame_rate_hz);
  if (!(f.point_rate_hz > 0.0)) {
    r.Fail(20, "frame rate " + std::to_string(f.point_rate_hz) + " Hz, expected > 0");
  }
  f.first_frame = static_cast<size_t>(std::max(h.first_frame, 1));
  size_t frames = h.last_frame >= h.first_frame
                      ? static_cast<size_t>(h.last_frame - h.first_frame + 1)
                      : 0;
  // Files over 65535 frames keep the real count in POINT:FRAMES.
  if (const Parameter* pf = f.Find("POINT", "FRAMES"); pf && !pf->numbers.empty()) {
    const size_t n = static_cast<size_t>(pf->AsUnsigned(0));
    if (n > frames) frames = n;
  }
  f.frame_count = frames;

  std::string units = "mm";
  size_t units_offset = param_start;
  if (const Parameter* pu = f.Find("POINT", "UNITS"); pu && !pu->strings.empty()) {
    units = pu->strings[0];
    units_offset = pu->file_offset;
  }
  double to_m = 0.0;
  if (units == "mm" || units.empty()) to_m = units::MmToM(1.0);
  else if (units == "m") to_m = 1.0;
  else r.Fail(units_offset, "parameter POINT:UNITS: '" + units + "', expected 'mm' or 'm'");

  // --- analog channels --------------------------------------------------------
  size_t samples = static_cast<size_t>(h.analog_samples_per_frame);
  size_t channels = 0;
  if (const Parameter* au = f.Find("ANALOG", "USED"); au && !au->numbers.empty()) {
    channels = static_cast<size_t>(au->AsUnsigned(0));
  } else if (samples > 0) {
    channels = static_cast<size_t>(h.analog_per_frame_total) / samples;
  }
  if (channels > 0 && samples == 0) {
    const double rate = NumberOr(f, "ANALOG", "RATE", 0.0);
    samples = static_cast<size_t>(std::lround(rate / f.point_rate_hz));
  }
  if (channels == 0) samples = 0;
  if (channels > 0 && static_cast<size_t>(h.analog_per_frame_total) != channels * samples &&
      h.analog_per_frame_total != 0) {
    r.Fail(4, "header says " + std::to_string(h.analog_per_frame_total) +
                  " analog values per frame but ANALOG:USED = " + std::to_string(channels) +
                  " x " + std::to_string(samples) + " samples per frame");
  }
  f.analog_samples_per_frame = samples;
  f.analog_rate_hz = f.point_rate_hz * static_cast<double>(samples);
  if (channels > 0) {
    f.analog_labels = CollectLabels(f, "ANALOG", channels);
    for (size_t i = f.analog_labels.size(); i < channels; ++i) {
      f.analog_labels.push_back("channel" + std::to_string(i + 1));
    }
    if (const Parameter* un = f.Find("ANALOG", "UNITS")) f.analog_units = un->strings;
    f.analog_units.resize(channels);
  }
  const double gen_scale = NumberOr(f, "ANALOG", "GEN_SCALE", 1.0);
  std::vector<double> ch_scale(channels, 1.0), ch_offset(channels, 0.0);
  bool unsigned_analog = false;
  if (const Parameter* fm = f.Find("ANALOG", "FORMAT"); fm && !fm->strings.empty()) {
    unsigned_analog = Upper(fm->strings[0]) == "UNSIGNED";
  }
  if (const Parameter* sc = f.Find("ANALOG", "SCALE")) {
    for (size_t c = 0; c < channels && c < sc->numbers.size(); ++c) ch_scale[c] = sc->numbers[c];
  }
  if (const Parameter* of = f.Find("ANALOG", "OFFSET")) {
    for (size_t c = 0; c < channels && c < of->numbers.size(); ++c) {
      ch_offset[c] = unsigned_analog ? of->AsUnsigned(c) : of->numbers[c];
    }
  }

  // --- data section -----------------------------------------------------------
  size_t data_block = static_cast<size_t>(h.data_block);
  if (const Parameter* ds = f.Find("POINT", "DATA_START"); ds && !ds->numbers.empty()) {
    data_block = static_cast<size_t>(ds->AsUnsigned(0));
  }
  if (frames > 0 && data_block < 2) {
    r.Fail(16, "data section at block " + std::to_string(data_block) + ", expected >= 2");
  }
  const size_t word = f.float_storage ? 4 : 2;
  const size_t frame_bytes = (4 * n_points + channels * samples) * word;
  const size_t data_start = (data_block - 1) * kBlockBytes;
  const size_t data_end = data_start + frames * frame_bytes;
  if (frames > 0 && data_end > bytes.size()) {
    const size_t complete = bytes.size() > data_start ? (bytes.size() - data_start) / frame_bytes : 0;
    r.Fail(bytes.size(), "truncated: " + std::to_string(frames) + " frames of " +
                             std::to_string(frame_bytes) + " bytes from byte " +
                             std::to_string(data_start) + " need " + std::to_string(data_end) +
                             " bytes, the file has " + std::to_string(bytes.size()) + " (" +
                             std::to_string(complete) + " complete frames)");
  }
  const double abs_scale = std::fabs(scale);
  f.points.assign(frames * n_points, Vec3{});
  f.residuals.assign(frames * n_points, -1.0f);
  f.analog.assign(frames * samples * channels, 0.0);
  for (size_t fr = 0; fr < frames; ++fr) {
    size_t q = data_start + fr * frame_bytes;
    for (size_t p = 0; p < n_points; ++p, q += 4 * word) {
      double x, y, z, res_word;
      if (f.float_storage) {
        x = static_cast<double>(r.F32(q));
        y = static_cast<double>(r.F32(q + 4));
        z = static_cast<double>(r.F32(q + 8));
        res_word = static_cast<double>(r.F32(q + 12));
      } else {
        x = r.I16(q) * scale;
        y = r.I16(q + 2) * scale;
        z = r.I16(q + 4) * scale;
        res_word = r.I16(q + 6);
      }
      const size_t k = fr * n_points + p;
      // The residual word: low byte = residual / |scale|, high byte = camera
      // mask; negative marks the point invalid for this frame.
      if (res_word < 0.0 || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
      const auto w = static_cast<int32_t>(res_word);
      f.residuals[k] = static_cast<float>((w & 0xff) * abs_scale);
      f.points[k] = Vec3{x * to_m, y * to_m, z * to_m};
    }
    for (size_t s = 0; s < samples; ++s) {
      for (size_t c = 0; c < channels; ++c, q += word) {
        double raw;
        if (f.float_storage) raw = static_cast<double>(r.F32(q));
        else if (unsigned_analog) raw = r.U16(q);
        else raw = r.I16(q);
        // A point may be invalid (a gap), but an analog sample has no such
        // mark: a non-finite one is a damaged file (datasets/number_rule.h).
        if (!std::isfinite(raw)) {
          r.Fail(q, "analog channel " + std::to_string(c + 1) + " '" + f.analog_labels[c] +
                        "', frame " + std::to_string(fr + f.first_frame) + ": " +
                        CompactNumber(raw) + " is not finite");
        }
        f.analog[(fr * samples + s) * channels + c] = (raw - ch_offset[c]) * ch_scale[c] * gen_scale;
      }
    }
  }

  // --- events -------------------------------------------------------------------
  if (const Parameter* times = f.Find("EVENT", "TIMES")) {
    const Parameter* labels = f.Find("EVENT", "LABELS");
    const Parameter* contexts = f.Find("EVENT", "CONTEXTS");
    size_t n = times->numbers.size() / 2;
    if (const Parameter* eu = f.Find("EVENT", "USED"); eu && !eu->numbers.empty()) {
      const auto declared = static_cast<size_t>(eu->AsUnsigned(0));
      if (declared > n) {
        r.Fail(times->file_offset, "parameter EVENT:TIMES holds " + std::to_string(n) +
                                       " times but EVENT:USED = " + std::to_string(declared));
      }
      n = declared;
    }
    for (size_t e = 0; e < n; ++e) {
      Event ev;
      ev.time_s = times->numbers[2 * e] * 60.0 + times->numbers[2 * e + 1];
      if (labels && e < labels->strings.size()) ev.label = labels->strings[e];
      if (contexts && e < contexts->strings.size()) ev.context = contexts->strings[e];
      f.events.push_back(std::move(ev));
    }
    std::stable_sort(f.events.begin(), f.events.end(),
                     [](const Event& a, const Event& b) { return a.time_s < b.time_s; });
  }
  return f;
}

File ReadC3d(const std::filesystem::path& path) {
  // One read of the known size: a treadmill trial is several MB, and the
  // stream-buffer copy of datasets::ReadFile doubled the import time.
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    throw InputError(path.string() + ": cannot open file (" +
                     (std::filesystem::exists(path) ? "permission denied" : "no such file") + ")");
  }
  const std::streamoff size = in.tellg();
  std::string bytes(static_cast<size_t>(std::max<std::streamoff>(size, 0)), '\0');
  in.seekg(0);
  if (size > 0 && !in.read(bytes.data(), size)) {
    throw InputError(path.string() + ": read error after " + std::to_string(in.gcount()) + " of " +
                     std::to_string(size) + " bytes");
  }
  return ParseC3d(bytes, path.string());
}

}  // namespace ankletune::datasets::c3d
