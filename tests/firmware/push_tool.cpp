// firmware_push_tool: the host half of the push replay (firmware/push_replay.h).
//   default-set OUT.bin
//       the block `ankletune push --iface sim` finds active on its simulated
//       device (the firmware boots with it, exported as a C header)
//   prepare LOG BOOT.bin MUTATION OUT
//       turns the host frames of a candump log of `ankletune push --iface sim
//       --log` into a replay input: a walking gait recorded on the host plant
//       with the boot set, and the frames shifted so that the device's safe
//       instants fall where they make it answer exactly as the simulated
//       device did (found by running the same replay on the host). MUTATION
//       none | drop-segment | flip-segment | flip-commit | truncate damages
//       the stream after that choice.
//   check LOG BOOT.bin NEW.bin MUTATION IN ANSWERS STEPS SUMMARY
//       judges the firmware's files: they must equal the host's replay of IN
//       byte for byte; with MUTATION none its answers must be the log's
//       device frames, the new set active from a safe instant on, and every
//       controller output that of a controller swapped to NEW.bin (read by
//       deploy/, not through CAN) at that step; with a damaged stream the
//       old set must still run (outputs of the boot set alone) and the
//       device must have aborted.
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers/can_protocol.h"
#include "controllers/parameter_block.h"
#include "controllers/prosthesis_controller.h"
#include "datasets/atomic_file.h"
#include "deploy/candump_log.h"
#include "deploy/parameter_set.h"
#include "firmware/push_replay.h"
#include "tests/firmware/golden_trajectory.h"

namespace fw = ankletune::firmware;
namespace fh = ankletune::firmware::host;
namespace c = ankletune::controllers;
namespace d = ankletune::deploy;

namespace {

constexpr uint8_t kNode = 1;
constexpr uint32_t kDeviceFirmware = 0x00010000;  // SimulatedDeviceOptions{}
constexpr c::ControllerMode kMode = c::ControllerMode::kAdmittance;
constexpr double kTibiaAmplitudeRad = 0.2976;
constexpr uint32_t kSearchFirstUs = 3'000'000;  // walking well established
constexpr uint32_t kSearchStepUs = 5'000;
constexpr uint32_t kSearchSpanUs = 1'500'000;   // one stride and then some
constexpr uint32_t kTailUs = 1'500'000;         // after the last frame (> receiver timeout)

// Files through datasets/ (outputs via temp file + rename).
std::string ReadAll(const std::string& path) { return ankletune::datasets::ReadFile(path); }
void WriteAll(const std::string& path, const std::string& bytes) {
  ankletune::datasets::WriteFileAtomic(path, bytes);
}

template <typename T>
std::vector<T> Records(const std::string& bytes, size_t offset, size_t count, const char* what) {
  if (offset > bytes.size() || (bytes.size() - offset) / sizeof(T) < count) {
    throw std::runtime_error(std::string(what) + ": file too short");
  }
  std::vector<T> v(count);
  if (count > 0) std::memcpy(v.data(), bytes.data() + offset, count * sizeof(T));
  return v;
}

bool IsDevice(const c::CanFrame& f) {
  return f.id > c::kCanResponseIdBase && f.id <= c::kCanResponseIdBase + c::kCanMaxNode;
}

bool SameFrame(const c::CanFrame& a, const c::CanFrame& b) {
  return a.id == b.id && a.len == b.len && a.flags == b.flags &&
         std::memcmp(a.data, b.data, a.len) == 0;
}

struct Log {
  std::vector<fw::PushFrame> host;    // times relative to the first frame
  std::vector<c::CanFrame> device;
};

Log ReadLog(const std::string& path) {
  const std::vector<d::CandumpRecord> records = d::ReadCandumpLog(path);
  if (records.empty()) throw std::runtime_error(path + ": no frames");
  Log log;
  for (const d::CandumpRecord& r : records) {
    if (IsDevice(r.frame)) {
      log.device.push_back(r.frame);
    } else {
      log.host.push_back({static_cast<uint32_t>(r.time_us - records.front().time_us), r.frame});
    }
  }
  return log;
}

std::vector<uint8_t> ImageOf(const std::string& path) {
  const d::ParameterSet set = d::ReadParameterSet(path);
  return d::BlockBytes(d::CanonicalBlock(set.block));
}

c::ParameterBlock BlockOf(const std::vector<uint8_t>& image) {
  c::ParameterBlock b;
  std::memcpy(static_cast<void*>(&b), image.data(), sizeof b);
  return b;
}

struct Replay {
  fw::PushInputHeader header{};
  std::vector<fw::GoldenInput> samples;
  std::vector<fw::PushFrame> frames;
};

struct ReplayResult {
  std::vector<fw::PushFrame> answers;
  std::vector<fw::GoldenOutput> steps;
  fw::PushOutputHeader summary{};
};

class VectorSink final : public fw::PushAnswerSink {
 public:
  void Answer(const fw::PushFrame& f) override { frames.push_back(f); }
  std::vector<fw::PushFrame> frames;
};

// The firmware's loop (push_replay_main.cpp) on the host.
ReplayResult ReplayOnHost(const Replay& r, const std::vector<uint8_t>& boot) {
  fw::PushReplayDevice::Options o;
  o.node = r.header.node;
  o.firmware_version = r.header.firmware_version;
  o.mode = static_cast<c::ControllerMode>(r.header.mode);
  const c::ParameterBlock b = BlockOf(boot);
  auto device = std::make_unique<fw::PushReplayDevice>(o, boot.data(),
                                                       static_cast<uint32_t>(boot.size()),
                                                       b.generation);
  if (!device->ok()) throw std::runtime_error("boot set refused by the replay device");
  VectorSink sink;
  ReplayResult out;
  size_t next = 0;
  for (uint32_t step = 0; step < r.header.step_count; ++step) {
    const size_t first = next;
    while (next < r.frames.size() && r.frames[next].time_us < (step + 1) * fw::kPushTickUs) ++next;
    out.steps.push_back(device->Tick(step, r.samples[step], r.frames.data() + first,
                                     static_cast<uint32_t>(next - first), &sink));
  }
  out.answers = sink.frames;
  out.summary = device->Summary();
  out.summary.step_count = r.header.step_count;
  out.summary.answer_count = static_cast<uint32_t>(out.answers.size());
  return out;
}

bool AnswersMatchLog(const std::vector<fw::PushFrame>& answers, const Log& log) {
  if (answers.size() != log.device.size()) return false;
  for (size_t i = 0; i < answers.size(); ++i) {
    if (!SameFrame(answers[i].frame, log.device[i])) return false;
  }
  return true;
}

Replay MakeReplay(const Log& log, const std::vector<uint8_t>& boot, uint32_t shift_us) {
  Replay r;
  for (fw::PushFrame f : log.host) {
    f.time_us += shift_us;
    r.frames.push_back(f);
  }
  const uint32_t end_us = r.frames.back().time_us + kTailUs;
  r.header = {fw::kPushInputMagic, fw::kPushVersion, end_us / fw::kPushTickUs,
              static_cast<uint32_t>(r.frames.size()), kNode,
              static_cast<uint8_t>(kMode), {0, 0}, kDeviceFirmware};
  r.samples = fh::RecordWalkingTrial(BlockOf(boot), kMode, kTibiaAmplitudeRad,
                                     static_cast<int>(r.header.step_count), false);
  return r;
}

// The shift at which the replayed device answers exactly as the log's.
uint32_t FindShift(const Log& log, const std::vector<uint8_t>& boot) {
  for (uint32_t s = kSearchFirstUs; s < kSearchFirstUs + kSearchSpanUs; s += kSearchStepUs) {
    if (AnswersMatchLog(ReplayOnHost(MakeReplay(log, boot, s), boot).answers, log)) return s;
  }
  throw std::runtime_error("no gait phase makes the replayed device answer as the log's");
}

void Mutate(const std::string& mutation, std::vector<fw::PushFrame>* frames) {
  if (mutation == "none") return;
  std::vector<size_t> segments;
  size_t commit = frames->size();
  for (size_t i = 0; i < frames->size(); ++i) {
    const c::CanFrame& f = (*frames)[i].frame;
    if (f.id == c::kCanSegmentIdBase + kNode) segments.push_back(i);
    if (f.id == c::kCanCommandIdBase + kNode && f.len > 0 &&
        f.data[0] == static_cast<uint8_t>(c::CanCommand::kCommit)) {
      commit = i;
    }
  }
  if (segments.size() < 4 || commit == frames->size()) {
    throw std::runtime_error("log has no transfer to damage");
  }
  const size_t middle = segments[segments.size() / 2];
  if (mutation == "drop-segment") {
    frames->erase(frames->begin() + static_cast<long>(middle));
  } else if (mutation == "flip-segment") {
    (*frames)[middle].frame.data[3] ^= 0x10;
  } else if (mutation == "flip-commit") {
    (*frames)[commit].frame.data[5] ^= 0x01;
  } else if (mutation == "truncate") {
    frames->resize(middle);
  } else {
    throw std::runtime_error("unknown mutation '" + mutation + "'");
  }
}

std::string Bytes(const Replay& r) {
  std::string out(reinterpret_cast<const char*>(&r.header), sizeof r.header);
  out.append(reinterpret_cast<const char*>(r.samples.data()), r.samples.size() * sizeof(fw::GoldenInput));
  out.append(reinterpret_cast<const char*>(r.frames.data()), r.frames.size() * sizeof(fw::PushFrame));
  return out;
}

Replay ParseReplay(const std::string& bytes) {
  Replay r;
  std::memcpy(&r.header, bytes.data(), std::min(bytes.size(), sizeof r.header));
  if (bytes.size() < sizeof r.header || r.header.magic != fw::kPushInputMagic) {
    throw std::runtime_error("not a push replay input");
  }
  r.samples = Records<fw::GoldenInput>(bytes, sizeof r.header, r.header.step_count, "input");
  r.frames = Records<fw::PushFrame>(bytes, sizeof r.header + r.samples.size() * sizeof(fw::GoldenInput),
                                    r.header.frame_count, "input");
  return r;
}

// Controller outputs of the boot set, swapped to `swap` before step swap_step
// (none when swap is null).
std::vector<fw::GoldenOutput> ControllerReference(const Replay& r, const c::ParameterBlock& boot,
                                                  const c::ParameterBlock* swap,
                                                  uint32_t swap_step) {
  auto ctl = std::make_unique<c::ProsthesisController>();
  ctl->Init(boot, kMode);
  std::vector<fw::GoldenOutput> out;
  for (uint32_t i = 0; i < r.header.step_count; ++i) {
    if (swap != nullptr && i == swap_step) ctl->RequestParameterSwap(*swap);
    fw::ApplyGoldenEvents(ctl.get(), r.samples[i].events);
    const c::ControlOutput o = ctl->Step(
        c::SensorSample{r.samples[i].ankle_angle_rad, r.samples[i].motor_position_m,
                        r.samples[i].tibia_gyro_rad_per_s},
        r.samples[i].period_s);
    out.push_back(fw::MakeGoldenOutput(o, ctl->state()));
  }
  return out;
}

int g_failures = 0;
void Check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what.c_str());
  if (!ok) ++g_failures;
}

bool SameOutputs(const std::vector<fw::GoldenOutput>& a, const std::vector<fw::GoldenOutput>& b,
                 size_t from = 0) {
  if (a.size() != b.size()) return false;
  for (size_t i = from; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof a[i]) != 0) {
      std::printf("  first difference at step %zu\n", i);
      return false;
    }
  }
  return true;
}

int Check(char** argv) {
  const Log log = ReadLog(argv[2]);
  const std::vector<uint8_t> boot = ImageOf(argv[3]);
  const std::vector<uint8_t> fresh = ImageOf(argv[4]);
  const std::string mutation = argv[5];
  const Replay r = ParseReplay(ReadAll(argv[6]));
  const std::string answers_bytes = ReadAll(argv[7]);
  const std::string steps_bytes = ReadAll(argv[8]);
  const std::string summary_bytes = ReadAll(argv[9]);
  fw::PushOutputHeader fs{};
  if (summary_bytes.size() != sizeof fs) throw std::runtime_error("summary: wrong size");
  std::memcpy(&fs, summary_bytes.data(), sizeof fs);
  const auto fa = Records<fw::PushFrame>(answers_bytes, 0, fs.answer_count, "answers");
  const auto fsteps = Records<fw::GoldenOutput>(steps_bytes, 0, fs.step_count, "steps");
  Check(answers_bytes.size() == fa.size() * sizeof(fw::PushFrame) &&
            steps_bytes.size() == fsteps.size() * sizeof(fw::GoldenOutput) &&
            fs.step_count == r.header.step_count,
        "firmware output files are complete");

  const ReplayResult host = ReplayOnHost(r, boot);
  Check(std::memcmp(&host.summary, &fs, sizeof fs) == 0, "summary equals the host replay's");
  Check(host.answers.size() == fa.size() &&
            std::memcmp(host.answers.data(), fa.data(), fa.size() * sizeof(fw::PushFrame)) == 0,
        "every CAN answer equals the host replay's, byte for byte");
  Check(SameOutputs(host.steps, fsteps), "every controller output equals the host replay's");

  const c::ParameterBlock boot_block = BlockOf(boot);
  const c::ParameterBlock new_block = BlockOf(fresh);
  Check(fs.boot_image_id == c::CanImageId(boot.data(), static_cast<uint32_t>(boot.size())),
        "the device booted with the compiled-in set");
  const std::vector<fw::GoldenOutput> old_only = ControllerReference(r, boot_block, nullptr, 0);
  if (mutation == "none") {
    Check(AnswersMatchLog(fa, log), "the answers are the log's device frames (" +
                                        std::to_string(log.device.size()) + "), in order");
    Check(fs.commit_step != fw::kNoStep && fs.swaps_applied == 1 &&
              fs.controller_image_id == c::CanImageId(fresh.data(), static_cast<uint32_t>(fresh.size())),
          "the controller runs the new set");
    Check(fs.active_image_id == c::CanImageId(fresh.data(), static_cast<uint32_t>(fresh.size())) &&
              fs.active_generation == new_block.generation,
          "the active slot holds the pushed image and generation");
    if (fs.commit_step != fw::kNoStep && fs.commit_step > 0) {
      Check(fsteps[fs.commit_step - 1].safe_instant == 1,
            "committed at a safe instant (step " + std::to_string(fs.commit_step) + ")");
      Check(SameOutputs(ControllerReference(r, boot_block, &new_block, fs.commit_step), fsteps),
            "outputs are those of a controller swapped to the new set at that step");
      Check(!SameOutputs(old_only, fsteps, fs.commit_step),
            "and not those of the old set after it");
    }
  } else {
    Check(fs.commit_step == fw::kNoStep && fs.swaps_applied == 0 &&
              fs.controller_image_id == fs.boot_image_id,
          "nothing was committed: the controller runs the old set");
    Check(fs.active_image_id == fs.boot_image_id, "the active slot still holds the old set");
    Check(SameOutputs(old_only, fsteps), "every output is the old set's");
    bool aborted = false;
    for (const fw::PushFrame& f : fa) {
      aborted |= f.frame.data[0] == static_cast<uint8_t>(c::CanCommand::kAbort);
    }
    Check(aborted, "the device aborted the damaged transfer");
    Check(!AnswersMatchLog(fa, log), "its answers depart from the undamaged session's");
  }
  std::printf("%s: %u steps, %zu host frames, %u answers, commit step %d\n", mutation.c_str(),
              fs.step_count, r.frames.size(), fs.answer_count,
              fs.commit_step == fw::kNoStep ? -1 : static_cast<int>(fs.commit_step));
  return g_failures == 0 ? 0 : 1;
}

int Run(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "default-set" && argc == 3) {
    d::ParameterSet set;
    set.block = c::MakeDefaultParameterBlock();
    d::WriteParameterSet(argv[2], set, d::ParameterFormat::kBinary);
    return 0;
  }
  if (cmd == "prepare" && argc == 6) {
    const Log log = ReadLog(argv[2]);
    const std::vector<uint8_t> boot = ImageOf(argv[3]);
    const uint32_t shift = FindShift(log, boot);
    Replay r = MakeReplay(log, boot, shift);
    Mutate(argv[4], &r.frames);
    r.header.frame_count = static_cast<uint32_t>(r.frames.size());
    WriteAll(argv[5], Bytes(r));
    std::printf("replay: %u steps, %u host frames shifted by %u ms, mutation %s\n",
                r.header.step_count, r.header.frame_count, shift / 1000, argv[4]);
    return 0;
  }
  if (cmd == "check" && argc == 10) return Check(argv);
  std::fprintf(stderr,
               "usage: %s default-set OUT | prepare LOG BOOT MUTATION OUT | check LOG BOOT NEW "
               "MUTATION IN ANSWERS STEPS SUMMARY\n",
               argv[0]);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "firmware_push_tool: %s\n", e.what());
    return 1;
  }
}
