// Sends OSC bundles over UDP (liblo) to one receiver, and VmcSender: the face state to a VMC
// receiver, one bundle per frame (vmc_messages.h).
//
// UDP has no connection: a receiver that is not listening (not started yet, quit, restarted) is
// not an error. A failed send is counted and the next frame is sent as usual; the first failure's
// reason is kept for the one line a caller reports at the end (Report), never one per frame.
//
// Not thread-safe: one sender per thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "avpuppet/core/face_state.h"
#include "avpuppet/live/vmc_messages.h"

namespace avp::live {

// Where to send: a host name or address and a UDP port.
struct OscEndpoint {
  std::string host = "127.0.0.1";
  int port = kDefaultVmcPort;
};

// "HOST:PORT", "HOST" (the default port) or ":PORT" (127.0.0.1). Throws std::invalid_argument
// naming `flag` for a port that is not a number in 1..65535 or an empty host.
OscEndpoint ParseEndpoint(const std::string& text, const std::string& flag,
                          int default_port = kDefaultVmcPort);

struct SendCounts {
  long long bundles = 0;  // handed to the network
  long long failed = 0;   // of which the system refused
  std::string first_error;
};

class OscSender {
 public:
  // Throws std::runtime_error naming the endpoint when the host cannot be resolved.
  explicit OscSender(const OscEndpoint& endpoint);
  ~OscSender();
  OscSender(const OscSender&) = delete;
  OscSender& operator=(const OscSender&) = delete;

  // All of `messages` in one bundle (time tag: immediately). Never throws for a network error.
  void Send(const std::vector<OscMessage>& messages);
  const SendCounts& counts() const { return counts_; }
  // One line: "N bundles to HOST:PORT" and, when some failed, how many and the first reason.
  std::string Report() const;

 private:
  struct Address;
  OscEndpoint endpoint_;
  std::unique_ptr<Address> address_;
  SendCounts counts_;
};

// The VMC protocol: VmcMessages per frame.
class VmcSender {
 public:
  explicit VmcSender(const OscEndpoint& endpoint) : osc_(endpoint) {}
  void Send(const FaceState& state, double time_s) { osc_.Send(VmcMessages(state, time_s)); }
  const SendCounts& counts() const { return osc_.counts(); }
  std::string Report() const { return "VMC: " + osc_.Report(); }

 private:
  OscSender osc_;
};

// The plain scheme: PlainOscMessages per frame.
class PlainOscSender {
 public:
  explicit PlainOscSender(const OscEndpoint& endpoint) : osc_(endpoint) {}
  void Send(const FaceState& state, double time_s) { osc_.Send(PlainOscMessages(state, time_s)); }
  std::string Report() const { return "OSC: " + osc_.Report(); }

 private:
  OscSender osc_;
};

}  // namespace avp::live
