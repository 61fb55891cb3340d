#include "avpuppet/appearance/dct.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace avp::appearance {
namespace {

// Rows 0..block-1 of the orthonormal DCT-II matrix of size n: C[k][i] = a_k cos(pi (2i+1) k / 2n).
std::vector<double> BasisRows(int n, int block) {
  std::vector<double> basis(static_cast<std::size_t>(block) * static_cast<std::size_t>(n));
  for (int k = 0; k < block; ++k) {
    const double a = std::sqrt((k == 0 ? 1.0 : 2.0) / n);
    for (int i = 0; i < n; ++i)
      basis[static_cast<std::size_t>(k * n + i)] = a * std::cos(M_PI * (2 * i + 1) * k / (2.0 * n));
  }
  return basis;
}

}  // namespace

PartialDct::PartialDct(int rows, int cols, int block) : rows_(rows), cols_(cols), block_(block) {
  if (block < 1 || block > rows || block > cols)
    throw std::invalid_argument("DCT block " + std::to_string(block) + " does not fit a " +
                                std::to_string(cols) + "x" + std::to_string(rows) + " patch");
  row_basis_ = BasisRows(rows, block);
  col_basis_ = BasisRows(cols, block);
}

std::vector<double> PartialDct::Block(const std::vector<float>& input) const {
  if (input.size() != static_cast<std::size_t>(rows_) * static_cast<std::size_t>(cols_))
    throw std::invalid_argument("DCT input has " + std::to_string(input.size()) +
                                " values, expected " + std::to_string(rows_ * cols_));
  // First along the rows (each image row -> block column coefficients), then down the columns.
  std::vector<double> half(static_cast<std::size_t>(rows_) * static_cast<std::size_t>(block_));
  for (int r = 0; r < rows_; ++r) {
    const float* x = input.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_);
    for (int l = 0; l < block_; ++l) {
      const double* c = col_basis_.data() + static_cast<std::size_t>(l * cols_);
      double sum = 0.0;
      for (int i = 0; i < cols_; ++i) sum += c[i] * x[i];
      half[static_cast<std::size_t>(r * block_ + l)] = sum;
    }
  }
  std::vector<double> out(static_cast<std::size_t>(block_) * static_cast<std::size_t>(block_), 0.0);
  for (int k = 0; k < block_; ++k) {
    const double* c = row_basis_.data() + static_cast<std::size_t>(k * rows_);
    double* y = out.data() + static_cast<std::size_t>(k * block_);
    for (int r = 0; r < rows_; ++r) {
      const double* h = half.data() + static_cast<std::size_t>(r * block_);
      for (int l = 0; l < block_; ++l) y[l] += c[r] * h[l];
    }
  }
  return out;
}

std::vector<float> PartialDct::Features(const std::vector<float>& input) const {
  const std::vector<double> block = Block(input);
  return std::vector<float>(block.begin() + 1, block.end());
}

}  // namespace avp::appearance
