// SocketCAN transport: the kernel frame conversion (always), the error a
// machine without PF_CAN gives, and a live push over vcan0 where PF_CAN and
// a vcan0 interface exist (skipped otherwise, with the reason).
#include <gtest/gtest.h>

#include <linux/can.h>
#include <linux/can/error.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <thread>

#include "controllers/can_parameter_hooks.h"
#include "controllers/can_protocol.h"
#include "controllers/can_receiver.h"
#include "controllers/parameter_block.h"
#include "deploy/can_host.h"
#include "deploy/parameter_set.h"
#include "deploy/socketcan_transport.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;

TEST(SocketCanCodec, ClassicStandardFrame) {
  CanFrame f{};
  f.id = 0x605;
  f.len = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(0xA0 + i);
  canfd_frame k;
  size_t mtu = 0;
  ToKernelFrame(f, &k, &mtu);
  EXPECT_EQ(mtu, sizeof(can_frame));  // CAN_MTU = 16
  EXPECT_EQ(k.can_id, 0x605u);
  EXPECT_EQ(k.len, 8);
  EXPECT_EQ(k.data[7], 0xA7);
  const CanFrame back = FromKernelFrame(k, mtu);
  EXPECT_EQ(back.id, 0x605u);
  EXPECT_EQ(back.flags, 0);
  EXPECT_EQ(std::memcmp(back.data, f.data, 8), 0);
}

TEST(SocketCanCodec, ExtendedRemoteAndFdFlags) {
  CanFrame f{};
  f.id = 0x1ABCDEF;
  f.flags = c::kCanFlagExtended | c::kCanFlagRemote;
  canfd_frame k;
  size_t mtu = 0;
  ToKernelFrame(f, &k, &mtu);
  EXPECT_EQ(k.can_id, 0x1ABCDEFu | CAN_EFF_FLAG | CAN_RTR_FLAG);
  EXPECT_EQ(FromKernelFrame(k, mtu).flags, c::kCanFlagExtended | c::kCanFlagRemote);

  f = CanFrame{};
  f.id = 0x685;
  f.len = 64;
  f.flags = c::kCanFlagFd | c::kCanFlagBrs;
  f.data[63] = 0x5A;
  ToKernelFrame(f, &k, &mtu);
  EXPECT_EQ(mtu, sizeof(canfd_frame));  // CANFD_MTU = 72
  EXPECT_EQ(k.flags, CANFD_BRS);
  EXPECT_EQ(k.len, 64);
  const CanFrame back = FromKernelFrame(k, mtu);
  EXPECT_EQ(back.flags, c::kCanFlagFd | c::kCanFlagBrs);
  EXPECT_EQ(back.data[63], 0x5A);
}

TEST(SocketCanCodec, ErrorFramesAreRecognisedAndDescribed) {
  canfd_frame k{};
  k.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  k.len = CAN_ERR_DLC;
  const CanFrame f = FromKernelFrame(k, sizeof(can_frame));
  EXPECT_EQ(f.flags, c::kCanFlagError);
  EXPECT_EQ(DescribeErrorFrame(f), "bus-off");
  k.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_ACK;
  k.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  EXPECT_EQ(DescribeErrorFrame(FromKernelFrame(k, sizeof(can_frame))),
            "controller: TX error passive, no ACK (no other node on the bus?)");
}

TEST(SocketCanLive, WithoutPfCanTheErrorSaysSo) {
  std::string why;
  if (SocketCanAvailable(&why)) GTEST_SKIP() << "PF_CAN is available here";
  try {
    SocketCanTransport t(SocketCanOptions{});
    ADD_FAILURE() << "opened a CAN socket without PF_CAN";
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("PF_CAN sockets are not available"), std::string::npos)
        << e.what();
  }
}

// A device on vcan0 in a thread: CanReceiver behind a SocketCanTransport.
TEST(SocketCanLive, PushOverVcan0) {
  std::string why;
  if (!SocketCanAvailable(&why)) {
    GTEST_SKIP() << "live SocketCAN test skipped: " << why
                 << " (needs PF_CAN and `ip link add dev vcan0 type vcan; ip link set vcan0 up`)";
  }
  constexpr uint8_t kNode = 4;
  SocketCanOptions device_side;
  device_side.iface = "vcan0";
  device_side.receive_ids = {c::kCanCommandIdBase + kNode, c::kCanSegmentIdBase + kNode};
  std::unique_ptr<SocketCanTransport> device_bus;
  try {
    device_bus = std::make_unique<SocketCanTransport>(device_side);
  } catch (const TransportError& e) {
    GTEST_SKIP() << "live SocketCAN test skipped: " << e.what();
  }
  class Standstill final : public c::CanDeviceHooks {
   public:
    uint32_t ValidateImage(const uint8_t* image, uint32_t size) override {
      return c::ParameterImageVerdict(image, size);
    }
    bool IsSafeInstant() override { return true; }
    void ApplyImage(const uint8_t*, uint32_t) override {}
  } hooks;
  c::CanReceiverConfig config;
  config.node_id = kNode;
  config.schema_id = c::kParameterSchemaVersion;
  auto flash = std::make_unique<c::CanSlotMemory>();
  auto rx = std::make_unique<c::CanReceiver>(config, &hooks, &flash->flash);
  const std::vector<uint8_t> first = BlockBytes(c::MakeDefaultParameterBlock());
  ASSERT_TRUE(rx->InstallActive(first.data(), static_cast<uint32_t>(first.size()), 0));
  std::atomic<bool> stop{false};
  std::thread device([&] {
    while (!stop) {
      std::optional<CanFrame> f = device_bus->Receive(1000);
      const auto now_ms = static_cast<uint32_t>(device_bus->NowUs() / 1000);
      if (f) rx->HandleFrame(*f, now_ms);
      rx->Poll(now_ms);
      CanFrame out;
      while (rx->PopTx(&out)) device_bus->Send(out);
    }
  });
  SocketCanOptions host_side;
  host_side.iface = "vcan0";
  host_side.receive_ids = {c::kCanResponseIdBase + kNode};
  SocketCanTransport host_bus(host_side);
  c::ParameterBlock next = c::MakeDefaultParameterBlock();
  next.generation = 9;
  c::SealParameterBlock(&next);
  CanHostOptions o;
  o.node = kNode;
  CanHost host(&host_bus, o);
  const PushResult r = host.Push(BlockBytes(next), c::kParameterSchemaVersion, 9);
  stop = true;
  device.join();
  EXPECT_EQ(r.verdict, PushVerdict::kApplied) << r.message;
  EXPECT_EQ(rx->active().generation, 9u);
}

}  // namespace
}  // namespace ankletune::deploy
