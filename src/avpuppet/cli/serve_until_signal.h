// The local servers' run loop (annotate, experiment serve): serve until Ctrl-C, SIGTERM or
// SIGHUP, then stop cleanly so the caller can print its summary and exit 0.
#pragma once

#include <functional>

namespace avp::cli {

// Runs `serve` (blocking) until SIGINT, SIGTERM or SIGHUP arrives (cli/interrupt.h), then calls
// `stop` from a watcher thread (a signal handler may only set a flag) and waits for `serve` to
// return. Restores the previous handlers afterwards. `stop` must make `serve` return and be safe
// from another thread.
void ServeUntilSignal(const std::function<void()>& serve, const std::function<void()>& stop);

}  // namespace avp::cli
