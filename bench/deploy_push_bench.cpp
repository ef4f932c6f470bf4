// Push duration over the loopback bus at 1 Mbit/s simulated bus timing
// against the bus-time lower bound (issue 10: a 4 KiB set must take
// <= 1.3x the bound).
//
// Lower bound = the data segment frames that must carry the stream
// (envelope + image) x their bits / bit rate, with each frame's bits counted
// by deploy::CountFrameBits: exact dynamic stuff bits over SOF..CRC for
// classic frames (CRC-15 computed), CAN FD fixed stuff bits, 3-bit
// intermission included. The measured push uses the same counter for every
// frame on the bus, so the ratio is protocol overhead (status reads,
// INITIATE, BLOCK_END/BLOCK_ACK per block, END, COMMIT, read-back, device
// turnaround 20 us), not a difference in bit counting. The unstuffed bound
// (47 + 8n bits per classic frame) is reported too.
//
// Counters: sim_ms (simulated push time), bound_ms, ratio, frames.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

#include "controllers/can_protocol.h"
#include "controllers/can_receiver.h"
#include "controllers/parameter_block.h"
#include "deploy/can_bit_timing.h"
#include "deploy/can_host.h"
#include "deploy/loopback_bus.h"

namespace {

namespace c = ankletune::controllers;
namespace d = ankletune::deploy;

// Accepts any image of the benchmark's size; always at standstill.
class BenchDevice final : public c::CanDeviceHooks {
 public:
  uint32_t ValidateImage(const uint8_t*, uint32_t) override { return 0; }
  bool IsSafeInstant() override { return true; }
  void ApplyImage(const uint8_t*, uint32_t) override {}
};

// The protocol names images by their trailing CRC-32 seal.
void Seal(std::vector<uint8_t>* image) {
  const uint32_t id = c::CanImageId(image->data(), static_cast<uint32_t>(image->size()));
  c::PutU32(image->data() + image->size() - 4, id);
}

struct Bound {
  double stuffed_ms = 0;
  double unstuffed_ms = 0;
  int frames = 0;
};

Bound LowerBound(const std::vector<uint8_t>& image, bool fd, const d::CanBitTiming& timing) {
  std::vector<uint8_t> stream(c::kCanEnvelopeBytes + image.size());
  c::CanEnvelope e{1, 0, 0xFFFFFFFF, 1, static_cast<uint32_t>(image.size()),
                   c::CanImageId(image.data(), static_cast<uint32_t>(image.size()))};
  c::EncodeEnvelope(e, stream.data());
  std::memcpy(stream.data() + c::kCanEnvelopeBytes, image.data(), image.size());
  const uint32_t seg = fd ? c::kCanFdSegmentBytes : c::kCanClassicSegmentBytes;
  const uint32_t n = static_cast<uint32_t>((stream.size() + seg - 1) / seg);
  Bound b;
  int64_t ns = 0;
  int64_t plain_bits = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t count = std::min<uint32_t>(seg, static_cast<uint32_t>(stream.size()) - i * seg);
    const c::CanFrame f = c::MakeSegment(1, fd, i, i + 1 == n, stream.data() + i * seg,
                                         static_cast<uint8_t>(count));
    ns += d::FrameDurationNs(f, timing);
    plain_bits += fd ? d::CountFrameBits(f).total() - d::CountFrameBits(f).stuff_bits
                     : 47 + 8 * f.len;
  }
  b.frames = static_cast<int>(n);
  b.stuffed_ms = static_cast<double>(ns) * 1e-6;
  b.unstuffed_ms = static_cast<double>(plain_bits) * 1e3 / static_cast<double>(timing.nominal_bit_rate);
  return b;
}

void PushOnce(benchmark::State& state, size_t image_bytes, bool fd) {
  std::vector<uint8_t> image(image_bytes);
  for (size_t i = 0; i < image.size(); ++i) image[i] = static_cast<uint8_t>(i * 131 + 7);
  Seal(&image);
  d::LoopbackOptions bus_options;  // 1 Mbit/s, device turnaround 20 us, no faults
  const Bound bound = LowerBound(image, fd, bus_options.timing);
  double sim_ms = 0;
  uint64_t frames = 0;
  BenchDevice hooks;
  c::CanReceiverConfig config;
  config.schema_id = 1;
  auto flash = std::make_unique<c::CanSlotMemory>();
  for (auto _ : state) {
    state.PauseTiming();
    auto rx = std::make_unique<c::CanReceiver>(config, &hooks, &flash->flash);
    std::vector<uint8_t> first(image_bytes, 0);
    Seal(&first);
    rx->InstallActive(first.data(), static_cast<uint32_t>(first.size()), 0);
    d::LoopbackBus bus(rx.get(), bus_options);
    d::CanHostOptions o;
    o.fd = fd;
    d::CanHost host(&bus, o);
    state.ResumeTiming();
    const int64_t t0 = bus.now_ns();
    const d::PushResult r = host.Push(image, 1, 1);
    const int64_t t1 = bus.now_ns();
    if (r.verdict != d::PushVerdict::kApplied) state.SkipWithError(r.message.c_str());
    sim_ms = static_cast<double>(t1 - t0) * 1e-6;
    frames = bus.stats().frames_on_bus;
  }
  state.counters["sim_ms"] = sim_ms;
  state.counters["bound_ms"] = bound.stuffed_ms;
  state.counters["bound_unstuffed_ms"] = bound.unstuffed_ms;
  state.counters["ratio"] = sim_ms / bound.stuffed_ms;
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["bound_frames"] = bound.frames;
}

void BM_Push4KiBClassic(benchmark::State& state) { PushOnce(state, 4096, false); }
void BM_Push4KiBFd(benchmark::State& state) { PushOnce(state, 4096, true); }
void BM_PushParameterBlockClassic(benchmark::State& state) {
  PushOnce(state, sizeof(c::ParameterBlock), false);
}
void BM_PushParameterBlockFd(benchmark::State& state) {
  PushOnce(state, sizeof(c::ParameterBlock), true);
}

BENCHMARK(BM_Push4KiBClassic)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Push4KiBFd)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PushParameterBlockClassic)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PushParameterBlockFd)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
