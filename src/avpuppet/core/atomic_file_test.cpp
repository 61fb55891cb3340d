#include "avpuppet/core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "avpuppet/core/testing/temp_dir.h"

namespace avp {
namespace {

namespace fs = std::filesystem;

// The pid of a process that has ended (and been reaped).
pid_t EndedPid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

void Touch(const fs::path& p) { std::ofstream(p) << "partial\n"; }

TEST(AtomicFile, TheTemporaryNameKeepsTheExtensionAndThePid) {
  EXPECT_EQ(PartialPath("dir/out.mp4"),
            fs::path("dir/out.partial-" + std::to_string(getpid()) + ".mp4"));
}

TEST(AtomicFile, StaleTemporariesOfEndedProcessesAreRemovedByTheNextWriter) {
  testing::TempDir dir;
  const std::string dead = std::to_string(EndedPid());
  const std::string alive = std::to_string(getppid());  // our parent runs
  const fs::path stale = dir / ("out.partial-" + dead + ".csv");
  const fs::path running = dir / ("out.partial-" + alive + ".csv");
  const fs::path other_output = dir / ("other.partial-" + dead + ".csv");
  const fs::path other_extension = dir / ("out.partial-" + dead + ".mp4");
  const fs::path not_a_pid = dir / "out.partial-x1.csv";
  for (const fs::path& p : {stale, running, other_output, other_extension, not_a_pid}) Touch(p);
  {
    AtomicFileWriter writer(dir / "out.csv");
    writer.Write("frame\n");
    writer.Commit();
  }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(running));
  EXPECT_TRUE(fs::exists(other_output));
  EXPECT_TRUE(fs::exists(other_extension));
  EXPECT_TRUE(fs::exists(not_a_pid));
  EXPECT_TRUE(fs::exists(dir / "out.csv"));
}

TEST(AtomicFile, WithoutCommitNothingIsLeft) {
  testing::TempDir dir;
  {
    AtomicFileWriter writer(dir / "out.csv");
    writer.Write("frame\n");
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace avp
