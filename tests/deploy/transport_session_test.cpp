// `push --iface sim --log FILE` and `--replay FILE` as the commands use them:
// a simulated device that walks (commit waits for swing), a recorded
// session written atomically, and its replay reaching the same verdict.
#include <gtest/gtest.h>

#include <filesystem>

#include "controllers/parameter_block.h"
#include "deploy/push_file.h"
#include "deploy/transport_session.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;
namespace fs = std::filesystem;

TEST(TransportSession, SimulatedPushIsRecordedAndReplays) {
  const fs::path dir = fs::path(ANKLETUNE_BINARY_DIR) / "test_tmp" / "transport_session";
  fs::remove_all(dir);
  fs::create_directories(dir);
  ParameterSet set;
  set.block.admittance.feedback_gain_k = 0.55f;
  set.block.generation = 2;
  c::SealParameterBlock(&set.block);
  const fs::path log = dir / "push.log";
  {
    TransportRequest request;
    request.iface = "sim";
    request.log_path = log.string();
    request.node = 3;
    TransportSession session(request);
    CanHostOptions o;
    o.node = 3;
    const PushResult r = PushParameterSet(set, "set", session.transport(), o);
    EXPECT_EQ(r.verdict, PushVerdict::kApplied) << r.message;
    ASSERT_NE(session.simulated_device(), nullptr);
    EXPECT_EQ(session.simulated_device()->receiver().active().generation, 2u);
    EXPECT_EQ(session.simulated_device()->applications(), 2);  // boot + this push
    EXPECT_FALSE(fs::exists(log));  // written only when the session finishes
    EXPECT_EQ(session.Finish(), log.string());
  }
  ASSERT_TRUE(fs::exists(log));
  TransportRequest replay;
  replay.replay_path = log.string();
  TransportSession session(replay);
  CanHostOptions o;
  o.node = 3;
  const PushResult again = PushParameterSet(set, "set", session.transport(), o);
  EXPECT_EQ(again.verdict, PushVerdict::kApplied) << again.message;
  EXPECT_TRUE(session.replay()->finished());
}

TEST(TransportSession, MissingInterfaceOrPfCanIsATransportError) {
  TransportRequest request;
  request.iface = "nosuchcan7";
  try {
    TransportSession session(request);
    ADD_FAILURE() << "opened a CAN interface that does not exist";
  } catch (const TransportError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("no such CAN interface 'nosuchcan7'") != std::string::npos ||
                what.find("PF_CAN sockets are not available") != std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace ankletune::deploy
