// The verdict line and exit status of the push endings the command line
// cannot reach on its own (a device that never comes to a safe instant, an
// exception after frames went out), from real pushes on the simulated
// device; the line for every other ending is seen in push_cli_test.cpp.
#include "deploy/push_verdict.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "controllers/parameter_block.h"
#include "deploy/parameter_set.h"
#include "deploy/push_file.h"
#include "deploy/simulated_device.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;

std::string Hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

ParameterSet Set() {
  ParameterSet set;
  set.block.admittance.k_d_nm_per_rad = 12.0f * c::kNmPerDegInNmPerRad;
  set.block.generation = 9;
  c::SealParameterBlock(&set.block);
  set.firmware_min = 0x00010000;
  set.firmware_max = 0x0001FFFF;
  return set;
}

TEST(PushVerdict, NoSafeInstantWithinTheCommitTimeoutIsNotApplied) {
  SimulatedDeviceOptions o;
  o.swing_start = 0.99;  // a swing phase of zero length: never a safe instant
  o.swing_end = 0.99;
  SimulatedDevice device(o, c::MakeDefaultParameterBlock());
  const int applications_before = device.applications();
  CanHostOptions host;
  host.commit_timeout_us = 300'000;
  const PushResult r = PushParameterSet(Set(), "set.json", &device.bus(), host);
  const VerdictLine v = DescribePushVerdict(r, 1, FindOutCommand("sim", 1, false));
  EXPECT_EQ(v.exit_code, 3);
  EXPECT_EQ(v.text.rfind("not applied: ", 0), 0u) << v.text;
  EXPECT_NE(v.text.find("no safe instant within 300 ms"), std::string::npos) << v.text;
  EXPECT_NE(v.text.find("the device keeps CRC " + Hex(c::MakeDefaultParameterBlock().crc32) +
                        ", generation 0"),
            std::string::npos)
      << v.text;
  EXPECT_EQ(device.applications(), applications_before);
}

TEST(PushVerdict, AnUnexpectedFailureAfterFramesWentOutIsUnknown) {
  const VerdictLine v = UnknownVerdict("out of memory", FindOutCommand("can0", 5, true));
  EXPECT_EQ(v.exit_code, 4);
  EXPECT_EQ(v.text, "unknown: out of memory; find out with: ankletune inspect --iface can0 "
                    "--node 5 --fd");
  const VerdictLine before = NothingSentVerdict("no such file");
  EXPECT_EQ(before.exit_code, 2);
  EXPECT_EQ(before.text, "not applied: no such file (nothing was sent)");
}

}  // namespace
}  // namespace ankletune::deploy
