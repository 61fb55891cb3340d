// Test-only: the message a call throws, for asserting that errors name their file.
#pragma once

#include <stdexcept>
#include <string>

namespace avp::testing {

// The what() of the std::runtime_error `f` throws, or "" if it throws none.
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace avp::testing
