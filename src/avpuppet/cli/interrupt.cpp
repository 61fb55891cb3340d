#include "avpuppet/cli/interrupt.h"

#include <atomic>
#include <csignal>

#include "avpuppet/core/temporaries.h"

namespace avp::cli {
namespace {

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

// The first signal asks the job to stop; a second, while it has not yet, ends the process as
// the signal would (removing the temporaries first), so a job stuck between its checks can
// still be stopped without SIGKILL.
extern "C" void OnInterruptSignal(int signal) {
  if (g_interrupted.exchange(true)) EndWithSignal(signal);
}

}  // namespace

Interrupt::Interrupt() {
  g_interrupted = false;
  for (int i = 0; i < 3; ++i) {
    previous_[i] = std::signal(kSignals[i], OnInterruptSignal);
    if (previous_[i] == SIG_ERR) previous_[i] = SIG_DFL;
  }
}

Interrupt::~Interrupt() {
  for (int i = 0; i < 3; ++i) std::signal(kSignals[i], previous_[i]);
}

bool Interrupt::interrupted() const { return g_interrupted.load(); }

}  // namespace avp::cli
