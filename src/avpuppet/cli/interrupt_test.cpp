#include "avpuppet/cli/interrupt.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include "avpuppet/core/atomic_file.h"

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

TEST(Interrupt, ASecondSignalEndsTheProcessWithoutItsTemporaries) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("avp_interrupt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const pid_t pid = ::fork();
  if (pid == 0) {
    Interrupt interrupt;
    std::ofstream(PartialPath(dir / "out.mp4")) << "half a video";
    std::raise(SIGTERM);
    if (!interrupt.interrupted()) ::_exit(2);
    std::raise(SIGTERM);  // a job stuck between its checks: the second one ends it
    ::_exit(3);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace avp::cli
