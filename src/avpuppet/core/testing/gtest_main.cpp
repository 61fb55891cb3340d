// main() of every GoogleTest executable: GoogleTest's own, except for skips. A run in which
// every test that ran was skipped (no data, no backend) exits with kSkipExitCode, which CTest
// reports as "Skipped" (SKIP_RETURN_CODE in cmake/avpuppet.cmake) instead of counting it as
// passed; where the data must be there (AVP_REQUIRE_DATA=1), such a run fails. A run that
// selects no test at all (a --gtest_filter that matches nothing: a stage's unit tests share one
// executable, and each test file runs it on its own suites) fails too.
#include <gtest/gtest.h>

#include <cstdio>

#include "avpuppet/core/data_dir.h"

namespace {
constexpr int kSkipExitCode = 77;  // the automake convention
}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int status = RUN_ALL_TESTS();
  const ::testing::UnitTest& run = *::testing::UnitTest::GetInstance();
  if (run.test_to_run_count() == 0) {
    std::fprintf(stderr, "no test matched: check --gtest_filter\n");
    return 1;
  }
  if (status != 0 || run.successful_test_count() > 0 || run.skipped_test_count() == 0)
    return status;
  if (avp::DataRequired()) {
    std::fprintf(stderr, "every test skipped, and AVP_REQUIRE_DATA=1 says nothing may skip\n");
    return 1;
  }
  return kSkipExitCode;
}
