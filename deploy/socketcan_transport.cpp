// SocketCAN raw transport (see socketcan_transport.h).
#include "deploy/socketcan_transport.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "controllers/can_frame.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;
namespace {

std::string Errno() { return std::strerror(errno); }

}  // namespace

bool SocketCanAvailable(std::string* why) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) {
    if (why) *why = "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " + Errno();
    return false;
  }
  ::close(s);
  return true;
}

void ToKernelFrame(const CanFrame& f, canfd_frame* out, size_t* mtu) {
  std::memset(out, 0, sizeof *out);
  canid_t id = 0;
  if ((f.flags & c::kCanFlagExtended) != 0) {
    id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
  } else {
    id = f.id & CAN_SFF_MASK;
  }
  if ((f.flags & c::kCanFlagRemote) != 0) id |= CAN_RTR_FLAG;
  out->can_id = id;
  const bool fd = (f.flags & c::kCanFlagFd) != 0;
  out->len = f.len;
  if (fd) {
    if ((f.flags & c::kCanFlagBrs) != 0) out->flags |= CANFD_BRS;
    if ((f.flags & c::kCanFlagEsi) != 0) out->flags |= CANFD_ESI;
  }
  std::memcpy(out->data, f.data, f.len);
  *mtu = fd ? CANFD_MTU : CAN_MTU;
}

CanFrame FromKernelFrame(const canfd_frame& in, size_t bytes_read) {
  CanFrame f{};
  const bool fd = bytes_read == CANFD_MTU;
  if ((in.can_id & CAN_ERR_FLAG) != 0) {
    f.flags |= c::kCanFlagError;
    f.id = in.can_id & CAN_ERR_MASK;
  } else if ((in.can_id & CAN_EFF_FLAG) != 0) {
    f.flags |= c::kCanFlagExtended;
    f.id = in.can_id & CAN_EFF_MASK;
  } else {
    f.id = in.can_id & CAN_SFF_MASK;
  }
  if ((in.can_id & CAN_RTR_FLAG) != 0) f.flags |= c::kCanFlagRemote;
  if (fd) {
    f.flags |= c::kCanFlagFd;
    if ((in.flags & CANFD_BRS) != 0) f.flags |= c::kCanFlagBrs;
    if ((in.flags & CANFD_ESI) != 0) f.flags |= c::kCanFlagEsi;
  }
  const uint8_t max = fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
  f.len = in.len > max ? max : in.len;
  std::memcpy(f.data, in.data, f.len);
  return f;
}

std::string DescribeErrorFrame(const CanFrame& f) {
  std::string s;
  auto add = [&](const char* what) { s += (s.empty() ? "" : ", ") + std::string(what); };
  const uint32_t id = f.id;
  if (id & CAN_ERR_BUSOFF) add("bus-off");
  if (id & CAN_ERR_TX_TIMEOUT) add("TX timeout");
  if (id & CAN_ERR_LOSTARB) add("lost arbitration");
  if (id & CAN_ERR_CRTL) {
    const uint8_t d1 = f.len > 1 ? f.data[1] : 0;
    if (d1 & CAN_ERR_CRTL_RX_OVERFLOW) add("controller: RX buffer overflow");
    if (d1 & CAN_ERR_CRTL_TX_OVERFLOW) add("controller: TX buffer overflow");
    if (d1 & CAN_ERR_CRTL_RX_WARNING) add("controller: RX error warning");
    if (d1 & CAN_ERR_CRTL_TX_WARNING) add("controller: TX error warning");
    if (d1 & CAN_ERR_CRTL_RX_PASSIVE) add("controller: RX error passive");
    if (d1 & CAN_ERR_CRTL_TX_PASSIVE) add("controller: TX error passive");
    if (d1 == 0) add("controller problem");
  }
  if (id & CAN_ERR_PROT) add("protocol violation");
  if (id & CAN_ERR_TRX) add("transceiver problem");
  if (id & CAN_ERR_ACK) add("no ACK (no other node on the bus?)");
  if (id & CAN_ERR_BUSERROR) add("bus error");
  if (id & CAN_ERR_RESTARTED) add("controller restarted");
  return s.empty() ? "error frame" : s;
}

SocketCanTransport::SocketCanTransport(const SocketCanOptions& options) : options_(options) {
  const std::string& name = options_.iface;
  if (name.empty() || name.size() >= IFNAMSIZ) {
    throw TransportError("CAN interface name '" + name + "' is empty or longer than " +
                         std::to_string(IFNAMSIZ - 1) + " characters");
  }
  fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd_ < 0) {
    throw TransportError("PF_CAN sockets are not available on this kernel (socket(PF_CAN, "
                         "SOCK_RAW, CAN_RAW): " + Errno() + "); load the can and can_raw modules");
  }
  auto fail = [&](const std::string& what) {
    ::close(fd_);
    fd_ = -1;
    throw TransportError(what);
  };
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
    fail("no such CAN interface '" + name + "' (" + Errno() +
         "); list them with `ip -details link show type can`");
  }
  if (options_.fd) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
      fail(name + " does not support CAN FD frames (" + Errno() + ")");
    }
  }
  if (!options_.receive_ids.empty()) {
    std::vector<can_filter> filters;
    for (uint32_t id : options_.receive_ids) filters.push_back({id & CAN_SFF_MASK, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                     static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
      fail("cannot set receive filters on " + name + " (" + Errno() + ")");
    }
  }
  if (options_.error_frames) {
    const can_err_mask_t mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                                CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR |
                                CAN_ERR_RESTARTED;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) {
      fail("cannot enable error frames on " + name + " (" + Errno() + ")");
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    fail("cannot bind to " + name + " (" + Errno() + ")");
  }
}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

int64_t SocketCanTransport::NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void SocketCanTransport::Send(const CanFrame& frame) {
  if ((frame.flags & c::kCanFlagFd) != 0 && !options_.fd) {
    throw TransportError("CAN FD frame on " + options_.iface + " opened without --fd");
  }
  canfd_frame k;
  size_t mtu = 0;
  ToKernelFrame(frame, &k, &mtu);
  // The TX queue may be full for a moment (ENOBUFS): wait for room, bounded.
  for (int attempt = 0;; ++attempt) {
    const ssize_t n = ::write(fd_, &k, mtu);
    if (n == static_cast<ssize_t>(mtu)) return;
    if (n < 0 && errno == ENOBUFS && attempt < 1000) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 1);
      continue;
    }
    if (n < 0 && errno == ENETDOWN) throw TransportError(options_.iface + " is down (ip link set " + options_.iface + " up)");
    throw TransportError("write to " + options_.iface + " failed: " +
                         (n < 0 ? Errno() : "short write") +
                         (last_error_.empty() ? "" : "; last bus error: " + last_error_));
  }
}

std::optional<CanFrame> SocketCanTransport::Receive(int64_t timeout_us) {
  const int64_t deadline = NowUs() + timeout_us;
  for (;;) {
    const int64_t left = deadline - NowUs();
    if (left < 0) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>((left + 999) / 1000));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw TransportError("poll on " + options_.iface + " failed: " + Errno());
    if (r == 0) return std::nullopt;
    canfd_frame k{};
    const ssize_t n = ::read(fd_, &k, sizeof k);
    if (n < 0) {
      if (errno == ENETDOWN) throw TransportError(options_.iface + " went down");
      throw TransportError("read from " + options_.iface + " failed: " + Errno());
    }
    if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) continue;
    CanFrame f = FromKernelFrame(k, static_cast<size_t>(n));
    if ((f.flags & c::kCanFlagError) != 0) {
      ++error_frames_;
      last_error_ = DescribeErrorFrame(f);
      if ((f.id & CAN_ERR_BUSOFF) != 0) {
        throw TransportError("bus-off on " + options_.iface +
                             ": the controller stopped after too many errors (check wiring, "
                             "termination and bit rate; `ip link set " + options_.iface +
                             " type can restart-ms 100`)");
      }
      continue;
    }
    return f;
  }
}

}  // namespace ankletune::deploy
