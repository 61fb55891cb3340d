#include "avpuppet/appearance/dct.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>

namespace avp::appearance {
namespace {

std::vector<float> Random(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 255.0f);
  std::vector<float> v(static_cast<std::size_t>(rows * cols));
  for (float& x : v) x = u(rng);
  return v;
}

// cv::dct is the reference: our partial transform must give its top-left block.
void ExpectMatchesOpenCv(const std::vector<float>& input, int rows, int cols, int block) {
  cv::Mat in(rows, cols, CV_64F), out;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) in.at<double>(r, c) = input[std::size_t(r * cols + c)];
  cv::dct(in, out);
  const std::vector<double> ours = PartialDct(rows, cols, block).Block(input);
  for (int k = 0; k < block; ++k)
    for (int l = 0; l < block; ++l)
      // Float arithmetic on 0..255 inputs: coefficients up to ~6000, agreement to 1e-3.
      ASSERT_NEAR(ours[std::size_t(k * block + l)], out.at<double>(k, l), 1e-3)
          << rows << "x" << cols << " coefficient (" << k << ", " << l << ")";
}

TEST(PartialDct, MatchesOpenCvOnRandomPatches) {
  ExpectMatchesOpenCv(Random(20, 32, 1), 20, 32, 15);  // the eye patch
  ExpectMatchesOpenCv(Random(28, 40, 2), 28, 40, 13);  // the mouth patch
  ExpectMatchesOpenCv(Random(16, 16, 3), 16, 16, 16);  // the whole transform
}

TEST(PartialDct, ConstantPatchHasOnlyDc) {
  const std::vector<float> flat(20 * 32, 7.0f);
  const std::vector<double> block = PartialDct(20, 32, 15).Block(flat);
  EXPECT_NEAR(block[0], 7.0 * std::sqrt(20.0 * 32.0), 1e-4);
  for (std::size_t i = 1; i < block.size(); ++i) EXPECT_NEAR(block[i], 0.0, 1e-5);
}

TEST(PartialDct, CosineGoesToItsOwnCoefficient) {
  // A horizontal cosine of frequency 3 along 32 columns: all energy in coefficient (0, 3).
  std::vector<float> wave(20 * 32);
  for (int r = 0; r < 20; ++r)
    for (int c = 0; c < 32; ++c)
      wave[std::size_t(r * 32 + c)] = float(std::cos(M_PI * (2 * c + 1) * 3 / 64.0));
  const std::vector<double> block = PartialDct(20, 32, 15).Block(wave);
  for (std::size_t i = 0; i < block.size(); ++i)
    EXPECT_NEAR(block[i], i == 3 ? std::sqrt(20.0 * 32.0 / 2.0) : 0.0, 1e-5) << i;
}

TEST(PartialDct, FeaturesDropOnlyDc) {
  const std::vector<float> input = Random(20, 32, 4);
  const PartialDct dct(20, 32, 15);
  const std::vector<float> features = dct.Features(input);
  const std::vector<double> block = dct.Block(input);
  ASSERT_EQ(features.size(), 224u);
  for (std::size_t i = 0; i < features.size(); ++i) EXPECT_NEAR(features[i], block[i + 1], 1e-3);
}

TEST(PartialDct, RejectsBlocksLargerThanThePatch) {
  EXPECT_THROW(PartialDct(12, 32, 13), std::invalid_argument);
  EXPECT_THROW(PartialDct(20, 32, 0), std::invalid_argument);
  EXPECT_THROW(PartialDct(20, 32, 15).Block(std::vector<float>(10)), std::invalid_argument);
}

}  // namespace
}  // namespace avp::appearance
