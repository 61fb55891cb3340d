#include "avpuppet/appearance/frame_selection.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>

namespace avp::appearance {
namespace {

// cv::kmeans draws its k-means++ seeds from cv::theRNG(), this thread's generator, and takes no
// generator of its own. It is seeded here so that a selection depends only on its options, and
// put back afterwards so that the caller's generator is as it was (no state leaks out of the
// library).
class SeededThreadRng {
 public:
  explicit SeededThreadRng(std::uint64_t seed) : saved_(cv::theRNG().state) {
    cv::theRNG().state = seed;
  }
  ~SeededThreadRng() { cv::theRNG().state = saved_; }
  SeededThreadRng(const SeededThreadRng&) = delete;
  SeededThreadRng& operator=(const SeededThreadRng&) = delete;

 private:
  std::uint64_t saved_;
};

}  // namespace

std::vector<int> SelectFrames(const std::vector<std::vector<float>>& features,
                              const SelectionOptions& options) {
  if (features.empty()) throw std::invalid_argument("no frames to select from");
  const int n = static_cast<int>(features.size());
  const int dim = static_cast<int>(features.front().size());
  cv::Mat data(n, dim, CV_32F);
  for (int i = 0; i < n; ++i) {
    if (static_cast<int>(features[std::size_t(i)].size()) != dim)
      throw std::invalid_argument("feature vectors of different lengths");
    std::copy(features[std::size_t(i)].begin(), features[std::size_t(i)].end(), data.ptr<float>(i));
  }
  const int k = std::clamp(static_cast<int>(std::lround(options.fraction * n)),
                           std::min(options.min_count, n), n);
  if (k == n) {
    std::vector<int> all(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) all[std::size_t(i)] = i;
    return all;
  }
  cv::Mat labels, centres;
  {
    const SeededThreadRng rng(options.seed);
    cv::kmeans(data, k, labels,
               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-4),
               options.attempts, cv::KMEANS_PP_CENTERS, centres);
  }
  // Each codeword's nearest member. A codeword that lost all its members (possible in k-means)
  // gives no frame; a frame nearest to two codewords is kept once.
  std::vector<int> nearest(static_cast<std::size_t>(k), -1);
  std::vector<double> distance(static_cast<std::size_t>(k),
                               std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    const int c = labels.at<int>(i);
    const double d = cv::norm(data.row(i), centres.row(c), cv::NORM_L2SQR);
    if (d < distance[std::size_t(c)]) distance[std::size_t(c)] = d, nearest[std::size_t(c)] = i;
  }
  std::set<int> chosen;
  for (int i : nearest)
    if (i >= 0) chosen.insert(i);
  return {chosen.begin(), chosen.end()};
}

}  // namespace avp::appearance
