// The 2D DCT-II (orthonormal, as OpenCV's cv::dct) restricted to the low-frequency block: only
// the first k x k coefficients are computed, as C_k X C_k^T with precomputed basis rows (two
// small vectorised matrix products). It works for any patch size (cv::dct needs even sizes) and
// `avpuppet bench params` times it against cv::dct on the eye patch.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace avp::appearance {

class PartialDct {
 public:
  // A transform for rows x cols inputs keeping block x block coefficients (block <= both).
  // Throws std::invalid_argument for a block larger than the input.
  PartialDct(int rows, int cols, int block);

  // `input` is row-major rows x cols. Returns the block x block coefficients, row-major.
  std::vector<double> Block(const std::vector<float>& input) const;
  // The same without the DC term: block * block - 1 values.
  std::vector<float> Features(const std::vector<float>& input) const;

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int block() const { return block_; }

 private:
  int rows_, cols_, block_;
  Eigen::MatrixXf row_basis_;  // block x rows
  Eigen::MatrixXf col_basis_;  // cols x block (transposed)
};

}  // namespace avp::appearance
