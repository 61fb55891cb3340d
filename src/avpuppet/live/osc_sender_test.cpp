#include "avpuppet/live/osc_sender.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace avp::live {
namespace {

// The message of the std::invalid_argument ParseEndpoint throws, or "".
std::string ErrorOf(const std::string& text) {
  try {
    ParseEndpoint(text, "--vmc");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// A UDP socket on a free loopback port, to receive what the sender sends.
class Receiver {
 public:
  Receiver() {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t size = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &size);
    port_ = ntohs(a.sin_port);
    timeval timeout{2, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  }
  ~Receiver() { close(fd_); }
  int port() const { return port_; }
  std::string Receive() {
    char buf[65536];
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

TEST(ParseEndpoint, HostPortAndDefaults) {
  EXPECT_EQ(ParseEndpoint("192.168.1.5:40000", "--vmc").port, 40000);
  EXPECT_EQ(ParseEndpoint("192.168.1.5:40000", "--vmc").host, "192.168.1.5");
  EXPECT_EQ(ParseEndpoint("localhost", "--vmc").port, kDefaultVmcPort);
  EXPECT_EQ(ParseEndpoint(":9000", "--vmc").host, "127.0.0.1");
  EXPECT_NE(ErrorOf("h:0").find("--vmc h:0"), std::string::npos);
  EXPECT_NE(ErrorOf("h:x1"), "");
  EXPECT_NE(ErrorOf("h:70000"), "");
  EXPECT_NE(ErrorOf(""), "");
}

TEST(VmcSender, OneBundlePerFrame) {
  Receiver receiver;
  VmcSender sender({"127.0.0.1", receiver.port()});
  FaceState state;
  state[Blendshape::kJawOpen] = 0.5;
  sender.Send(state, 0.04);
  const std::string packet = receiver.Receive();
  ASSERT_GT(packet.size(), 16u);
  EXPECT_EQ(packet.substr(0, 8), std::string("#bundle\0", 8));
  EXPECT_NE(packet.find("JawOpen"), std::string::npos);
  EXPECT_NE(packet.find("/VMC/Ext/Bone/Pos"), std::string::npos);
  EXPECT_EQ(sender.counts().bundles, 1);
  EXPECT_EQ(sender.counts().failed, 0);
}

TEST(VmcSender, NobodyListeningIsNotAnError) {
  int port = 0;
  {
    Receiver gone;  // a port that was free a moment ago and now has nobody on it
    port = gone.port();
  }
  VmcSender sender({"127.0.0.1", port});
  for (int i = 0; i < 50; ++i) sender.Send(FaceState{}, i / 25.0);
  EXPECT_EQ(sender.counts().bundles, 50);
  EXPECT_NE(sender.Report().find("50 bundles to 127.0.0.1:" + std::to_string(port)),
            std::string::npos);
}

}  // namespace
}  // namespace avp::live
