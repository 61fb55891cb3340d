#include "avpuppet/live/osc_sender.h"

#include <lo/lo.h>

#include <charconv>
#include <stdexcept>
#include <type_traits>

namespace avp::live {

OscEndpoint ParseEndpoint(const std::string& text, const std::string& flag, int default_port) {
  OscEndpoint e;
  e.port = default_port;
  const std::size_t colon = text.rfind(':');
  e.host = text.substr(0, colon);
  if (colon != std::string::npos) {
    if (e.host.empty()) e.host = "127.0.0.1";
    const std::string port = text.substr(colon + 1);
    int value = 0;
    const auto [ptr, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || ptr != port.data() + port.size() || value < 1 || value > 65535)
      throw std::invalid_argument(flag + " " + text + ": the port must be a number in 1..65535");
    e.port = value;
  }
  if (e.host.empty()) throw std::invalid_argument(flag + ": give HOST:PORT, e.g. 127.0.0.1:39539");
  return e;
}

struct OscSender::Address {
  lo_address address = nullptr;
  ~Address() {
    if (address) lo_address_free(address);
  }
};

OscSender::OscSender(const OscEndpoint& endpoint)
    : endpoint_(endpoint), address_(std::make_unique<Address>()) {
  const std::string port = std::to_string(endpoint.port);
  address_->address = lo_address_new(endpoint.host.c_str(), port.c_str());
  if (!address_->address)
    throw std::runtime_error("OSC: cannot make an address of " + endpoint.host + ":" + port);
}

OscSender::~OscSender() = default;

void OscSender::Send(const std::vector<OscMessage>& messages) {
  lo_bundle bundle = lo_bundle_new(LO_TT_IMMEDIATE);
  for (const OscMessage& m : messages) {
    lo_message message = lo_message_new();
    for (const OscArgument& arg : m.args) {
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, int>)
              lo_message_add_int32(message, v);
            else if constexpr (std::is_same_v<T, float>)
              lo_message_add_float(message, v);
            else
              lo_message_add_string(message, v.c_str());
          },
          arg);
    }
    lo_bundle_add_message(bundle, m.address.c_str(), message);
  }
  const int sent = lo_send_bundle(address_->address, bundle);
  lo_bundle_free_recursive(bundle);
  ++counts_.bundles;
  if (sent < 0) {
    if (counts_.failed == 0) {
      // lo_address_errstr reports the resolution error when there is one, else strerror.
      const char* why = lo_address_errstr(address_->address);
      counts_.first_error = why ? why : "unknown error";
    }
    ++counts_.failed;
  }
}

std::string OscSender::Report() const {
  std::string out = std::to_string(counts_.bundles) + " bundles to " + endpoint_.host + ":" +
                    std::to_string(endpoint_.port);
  if (counts_.failed > 0)
    out += ", " + std::to_string(counts_.failed) + " not sent (first: " + counts_.first_error + ")";
  return out;
}

}  // namespace avp::live
