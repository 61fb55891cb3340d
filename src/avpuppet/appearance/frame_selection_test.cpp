#include "avpuppet/appearance/frame_selection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace avp::appearance {
namespace {

// 2000 frames around three common states plus 20 frames (1 %) of a rare, distant one: a blink.
std::vector<std::vector<float>> Frames(unsigned seed, std::vector<int>* rare) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  std::vector<std::vector<float>> frames;
  for (int i = 0; i < 2000; ++i) {
    const bool is_rare = i % 100 == 37;
    const int state = is_rare ? 3 : i % 3;
    std::vector<float> f(30);
    for (int k = 0; k < 30; ++k)
      f[std::size_t(k)] = noise(rng) + (k == state ? 12.0f : 0.0f) + (is_rare ? 20.0f : 0.0f);
    if (is_rare) rare->push_back(i);
    frames.push_back(std::move(f));
  }
  return frames;
}

TEST(SelectFrames, CountFollowsTheFraction) {
  std::vector<int> rare;
  const auto frames = Frames(1, &rare);
  SelectionOptions options;
  options.fraction = 0.017;
  const std::vector<int> chosen = SelectFrames(frames, options);
  // k-means may leave a codeword empty; then one fewer frame.
  EXPECT_LE(chosen.size(), 34u);
  EXPECT_GE(chosen.size(), 32u);
  EXPECT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
  EXPECT_EQ(std::set<int>(chosen.begin(), chosen.end()).size(), chosen.size());
}

TEST(SelectFrames, RareStatesAreSelectedAndChoicesSpread) {
  std::vector<int> rare;
  const auto frames = Frames(2, &rare);
  SelectionOptions options;
  options.fraction = 0.01;  // 20 codewords for 4 states
  const std::vector<int> chosen = SelectFrames(frames, options);
  int rare_chosen = 0;
  std::set<int> states;
  for (int i : chosen) {
    rare_chosen += std::count(rare.begin(), rare.end(), i) > 0;
    states.insert(std::count(rare.begin(), rare.end(), i) ? 3 : i % 3);
  }
  EXPECT_GE(rare_chosen, 1);     // the 1 % state is not drowned
  EXPECT_EQ(states.size(), 4u);  // every state is represented
  // Diversity: the chosen frames are further apart on average than random frames.
  const auto mean_distance = [&](const std::vector<int>& idx) {
    double sum = 0;
    int n = 0;
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = a + 1; b < idx.size(); ++b, ++n) {
        double d = 0;
        for (std::size_t k = 0; k < 30; ++k)
          d += std::pow(frames[std::size_t(idx[a])][k] - frames[std::size_t(idx[b])][k], 2);
        sum += std::sqrt(d);
      }
    return sum / n;
  };
  std::vector<int> random;
  for (std::size_t i = 0; i < chosen.size(); ++i) random.push_back(int(i * 97 % 2000));
  EXPECT_GT(mean_distance(chosen), 1.1 * mean_distance(random));
}

TEST(SelectFrames, ReproducibleAndBounded) {
  std::vector<int> rare;
  const auto frames = Frames(3, &rare);
  EXPECT_EQ(SelectFrames(frames, {}), SelectFrames(frames, {}));
  const std::vector<std::vector<float>> few(frames.begin(), frames.begin() + 5);
  EXPECT_EQ(SelectFrames(few, {}).size(), 5u);  // fewer frames than min_count: all of them
  EXPECT_THROW(SelectFrames({}, {}), std::invalid_argument);
  EXPECT_THROW(SelectFrames({{1.0f, 2.0f}, {1.0f}}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace avp::appearance
