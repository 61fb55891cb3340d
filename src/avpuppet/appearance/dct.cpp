#include "avpuppet/appearance/dct.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace avp::appearance {
namespace {

// Rows 0..block-1 of the orthonormal DCT-II matrix of size n: C[k][i] = a_k cos(pi (2i+1) k / 2n).
Eigen::MatrixXf BasisRows(int n, int block) {
  Eigen::MatrixXf basis(block, n);
  for (int k = 0; k < block; ++k) {
    const double a = std::sqrt((k == 0 ? 1.0 : 2.0) / n);
    for (int i = 0; i < n; ++i)
      basis(k, i) = static_cast<float>(a * std::cos(M_PI * (2 * i + 1) * k / (2.0 * n)));
  }
  return basis;
}

}  // namespace

PartialDct::PartialDct(int rows, int cols, int block) : rows_(rows), cols_(cols), block_(block) {
  if (block < 1 || block > rows || block > cols)
    throw std::invalid_argument("DCT block " + std::to_string(block) + " does not fit a " +
                                std::to_string(cols) + "x" + std::to_string(rows) + " patch");
  row_basis_ = BasisRows(rows, block);
  col_basis_ = BasisRows(cols, block).transpose();
}

std::vector<double> PartialDct::Block(const std::vector<float>& input) const {
  if (input.size() != static_cast<std::size_t>(rows_) * static_cast<std::size_t>(cols_))
    throw std::invalid_argument("DCT input has " + std::to_string(input.size()) +
                                " values, expected " + std::to_string(rows_ * cols_));
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMajor> x(input.data(), rows_, cols_);
  const RowMajor y = row_basis_ * (x * col_basis_);  // block x block
  return std::vector<double>(y.data(), y.data() + y.size());
}

std::vector<float> PartialDct::Features(const std::vector<float>& input) const {
  const std::vector<double> block = Block(input);
  return std::vector<float>(block.begin() + 1, block.end());
}

}  // namespace avp::appearance
