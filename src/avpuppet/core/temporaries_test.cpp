#include "avpuppet/core/temporaries.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>

#include "avpuppet/core/atomic_file.h"

namespace avp {
namespace {

namespace fs = std::filesystem;

class TemporariesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("avp_temporaries_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `body` in a child process and returns its wait status.
  template <typename Body>
  static int InChild(Body body) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      body();
      ::_exit(0);
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return status;
  }

  int Entries() const {
    return static_cast<int>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }

  fs::path dir_;
};

TEST_F(TemporariesTest, WritersRecordTheirTemporariesOnlyWhileTheyExist) {
  const int before = RegisteredTemporaries();
  {
    AtomicFileWriter writer(dir_ / "a.csv");
    EXPECT_EQ(RegisteredTemporaries(), before + 1);
    StagingFolder folder(dir_ / "out", "choose another");
    EXPECT_EQ(RegisteredTemporaries(), before + 2);
    folder.Commit();
    EXPECT_EQ(RegisteredTemporaries(), before + 1);
  }
  EXPECT_EQ(RegisteredTemporaries(), before);
  WriteFileAtomically(dir_ / "b.txt", "b");
  const fs::path partial = PartialPath(dir_ / "c.mp4");
  EXPECT_EQ(RegisteredTemporaries(), before + 1);
  DiscardPartial(partial);
  EXPECT_EQ(RegisteredTemporaries(), before);
  UnregisterTemporary(dir_ / "never.csv");  // unknown: ignored
  EXPECT_EQ(RegisteredTemporaries(), before);
}

TEST_F(TemporariesTest, ASignalRemovesTheTemporariesAndStillEndsTheProcess) {
  const fs::path table = dir_ / "t.csv", folder = dir_ / "stimuli";
  pid_t sleeper = 0;
  int pipe_ends[2];
  ASSERT_EQ(::pipe(pipe_ends), 0);
  const int status = InChild([&] {
    RemoveTemporariesOnSignal();
    AtomicFileWriter writer(table);
    writer.Write("frame\n");
    StagingFolder staging(folder, "choose another");
    fs::create_directories(staging.staging() / "items" / "deep");
    std::ofstream(staging.staging() / "items" / "deep" / "a.mp4") << "x";
    std::ofstream(staging.staging() / "manifest.csv") << "x";
    // A child that would go on writing after this process died (ffmpeg encoding).
    const pid_t child = ::fork();
    if (child == 0) {
      ::pause();
      ::_exit(0);
    }
    RegisterChild(child);
    (void)!::write(pipe_ends[1], &child, sizeof child);
    ::kill(::getpid(), SIGTERM);
    ::pause();
  });
  ASSERT_EQ(::read(pipe_ends[0], &sleeper, sizeof sleeper), ssize_t(sizeof sleeper));
  ::close(pipe_ends[0]);
  ::close(pipe_ends[1]);
  ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_EQ(Entries(), 0) << "left: " << fs::directory_iterator(dir_)->path();
  const bool child_runs = ::kill(sleeper, 0) == 0;
  if (child_runs) ::kill(sleeper, SIGKILL);
  EXPECT_FALSE(child_runs) << "the child still runs";
}

TEST_F(TemporariesTest, ASignalTheParentHadIgnoredStaysIgnored) {
  const int status = InChild([&] {
    ::signal(SIGHUP, SIG_IGN);  // as nohup does
    RemoveTemporariesOnSignal();
    AtomicFileWriter writer(dir_ / "kept.csv");
    ::raise(SIGHUP);
    writer.Commit();
    ::_exit(3);
  });
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  EXPECT_TRUE(fs::exists(dir_ / "kept.csv"));
}

TEST_F(TemporariesTest, EndWithSignalRemovesThemFromAHandlerOfOnesOwn) {
  const fs::path video = dir_ / "v.mp4";
  const int status = InChild([&] {
    std::ofstream(PartialPath(video)) << "half a video";
    EndWithSignal(SIGINT);
  });
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGINT);
  EXPECT_EQ(Entries(), 0);
}

}  // namespace
}  // namespace avp
