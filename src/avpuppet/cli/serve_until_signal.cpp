#include "avpuppet/cli/serve_until_signal.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>

namespace avp::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop = true; }

}  // namespace

void ServeUntilSignal(const std::function<void()>& serve, const std::function<void()>& stop) {
  g_stop = false;
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  std::atomic<bool> served{false};
  std::thread watcher([&] {
    while (!g_stop && !served) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop();
  });
  serve();
  served = true;
  watcher.join();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace avp::cli
