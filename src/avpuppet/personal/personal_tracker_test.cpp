// Personal tracker training on inputs it must refuse.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/personal/personal_tracker.h"

namespace avp::personal {
namespace {

namespace fs = std::filesystem;

TEST(PersonalTracker, BadInputsAreNamed) {
  testing::TempDir dir;
  PersonalTrackerOptions options;
  options.backend = "svm";
  EXPECT_THROW(TrainPersonalTracker({"x.mp4"}, dir.path() / "t", options), std::invalid_argument);
  options.backend = "asm";
  EXPECT_THROW(
      TrainPersonalTracker({(dir.path() / "missing.mp4").string()}, dir.path() / "t", options),
      std::runtime_error);
  EXPECT_FALSE(fs::exists(dir.path() / "t"));
}

}  // namespace
}  // namespace avp::personal
