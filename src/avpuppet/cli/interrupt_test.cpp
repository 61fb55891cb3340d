#include "avpuppet/cli/interrupt.h"

#include <gtest/gtest.h>

#include <csignal>

namespace avp::cli {
namespace {

int g_outer_signal = 0;
extern "C" void OuterHandler(int signal) { g_outer_signal = signal; }

TEST(Interrupt, EachSignalSetsTheFlagInsteadOfEndingTheProcess) {
  for (int signal : {SIGINT, SIGTERM, SIGHUP}) {
    Interrupt interrupt;
    EXPECT_FALSE(interrupt.interrupted());
    std::raise(signal);
    EXPECT_TRUE(interrupt.interrupted()) << "signal " << signal;
  }
}

TEST(Interrupt, RestoresTheHandlersItFound) {
  std::signal(SIGHUP, OuterHandler);
  {
    Interrupt interrupt;
    std::raise(SIGHUP);
    EXPECT_TRUE(interrupt.interrupted());
    EXPECT_EQ(g_outer_signal, 0);
  }
  std::raise(SIGHUP);
  EXPECT_EQ(g_outer_signal, SIGHUP);
  std::signal(SIGHUP, SIG_DFL);
}

TEST(Interrupt, StartsClear) {
  {
    Interrupt first;
    std::raise(SIGINT);
  }
  Interrupt second;
  EXPECT_FALSE(second.interrupted());
}

}  // namespace
}  // namespace avp::cli
