// Test-only: `annotate_fixture DIR` writes the synthetic selection folder of
// testing/fixture_selection.h into DIR, `annotate_fixture --landmarks DIR` the landmark review
// folder of testing/fixture_review.h, for annotate_browser_test.sh.
#include <cstdio>
#include <exception>

#include <string>

#include "avpuppet/annotate/testing/fixture_review.h"
#include "avpuppet/annotate/testing/fixture_selection.h"

int main(int argc, char** argv) {
  const bool landmarks = argc == 3 && std::string(argv[1]) == "--landmarks";
  if (argc != 2 && !landmarks) {
    std::fprintf(stderr, "usage: annotate_fixture [--landmarks] DIR\n");
    return 2;
  }
  try {
    if (landmarks)
      avp::annotate::testing::WriteFixtureReview(argv[2]);
    else
      avp::annotate::testing::WriteFixtureSelection(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "annotate_fixture: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
