// Test-only: annotate_fixture DIR writes the synthetic selection folder of
// testing/fixture_selection.h into DIR, for annotate_browser_test.sh.
#include <cstdio>
#include <exception>

#include "avpuppet/annotate/testing/fixture_selection.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: annotate_fixture DIR\n");
    return 2;
  }
  try {
    avp::annotate::testing::WriteFixtureSelection(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "annotate_fixture: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
