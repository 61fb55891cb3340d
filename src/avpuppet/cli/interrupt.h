// Ctrl-C for the commands: while an Interrupt lives, SIGINT, SIGTERM and SIGHUP only set a
// flag, which a long job polls between frames to stop cleanly (and write nothing partial, or
// for `track` what it has); a second signal before it stops ends the process as the signal
// would, its temporaries removed (core/temporaries.h). The handlers found on construction come
// back on destruction: in the binary, those that remove the temporaries of a command that does
// not poll.
//
// One Interrupt at a time: the flag is process-wide (a signal handler can only reach globals).
#pragma once

namespace avp::cli {

class Interrupt {
 public:
  Interrupt();   // installs the handlers; clears the flag
  ~Interrupt();  // restores the handlers found on construction
  Interrupt(const Interrupt&) = delete;
  Interrupt& operator=(const Interrupt&) = delete;

  // One of the signals arrived since construction. Safe from any thread.
  bool interrupted() const;

 private:
  using Handler = void (*)(int);
  Handler previous_[3];
};

}  // namespace avp::cli
