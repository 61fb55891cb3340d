#include "avpuppet/cli/serve_until_signal.h"

#include <atomic>
#include <chrono>
#include <thread>

#include "avpuppet/cli/interrupt.h"

namespace avp::cli {

void ServeUntilSignal(const std::function<void()>& serve, const std::function<void()>& stop) {
  const Interrupt interrupt;
  std::atomic<bool> served{false};
  std::thread watcher([&] {
    while (!interrupt.interrupted() && !served)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop();
  });
  serve();
  served = true;
  watcher.join();
}

}  // namespace avp::cli
