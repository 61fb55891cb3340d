#include "avpuppet/io/pts.h"

#include "avpuppet/core/atomic_file.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "avpuppet/io/text_util.h"

namespace avp::io {

namespace fs = std::filesystem;
using internal::AtLine;
using internal::ParseDouble;
using internal::ParseInt;
using internal::Quoted;
using internal::Trim;

namespace {

// Splits "a b" into its two whitespace-separated tokens; false if there are not exactly two.
bool SplitPair(std::string_view line, std::string_view& first, std::string_view& second) {
  constexpr std::string_view kSpace = " \t";
  const std::size_t gap = line.find_first_of(kSpace);
  if (gap == std::string_view::npos) return false;
  first = line.substr(0, gap);
  second = Trim(line.substr(gap));
  return !second.empty() && second.find_first_of(kSpace) == std::string_view::npos;
}

}  // namespace

constexpr double kMaxCoordinate = 1e6;

std::vector<Point2> ReadPtsPoints(const fs::path& path) {
  const std::string text = internal::ReadFileText(path);

  enum class State { kHeader, kPoints, kDone } state = State::kHeader;
  std::optional<long long> declared;
  std::vector<Point2> points;
  std::size_t line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size() && state != State::kDone) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line = Trim(std::string_view(text).substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (line.empty()) continue;

    if (state == State::kHeader) {
      if (line == "{") {
        if (!declared) throw std::runtime_error(AtLine(path, line_number, "'{' before n_points"));
        // One point per line: a count the file cannot hold is refused before anything is
        // allocated for it.
        const auto lines_left = static_cast<long long>(
            std::count(text.begin() + static_cast<std::ptrdiff_t>(std::min(pos, text.size())),
                       text.end(), '\n') +
            1);
        if (*declared > lines_left)
          throw std::runtime_error(AtLine(path, line_number,
                                          "n_points is " + std::to_string(*declared) +
                                              " but the file has only " +
                                              std::to_string(lines_left) + " more lines"));
        points.reserve(static_cast<std::size_t>(*declared));
        state = State::kPoints;
        continue;
      }
      const std::size_t colon = line.find(':');
      if (colon == std::string_view::npos) {
        throw std::runtime_error(
            AtLine(path, line_number, "expected a 'key: value' header line, got " + Quoted(line)));
      }
      if (Trim(line.substr(0, colon)) == "n_points") {
        declared = ParseInt(Trim(line.substr(colon + 1)));
        if (!declared || *declared < 0) {
          throw std::runtime_error(AtLine(path, line_number, "bad n_points " + Quoted(line)));
        }
      }
      // Other keys ("version") carry nothing avpuppet needs.
      continue;
    }

    if (line == "}") {
      state = State::kDone;
      continue;
    }
    std::string_view xs;
    std::string_view ys;
    const std::optional<double> x = SplitPair(line, xs, ys) ? ParseDouble(xs) : std::nullopt;
    const std::optional<double> y = x ? ParseDouble(ys) : std::nullopt;
    if (!y) {
      throw std::runtime_error(
          AtLine(path, line_number, "expected a point 'x y', got " + Quoted(line)));
    }
    // Image coordinates: finite, and within a million pixels of the image.
    if (!std::isfinite(*x) || !std::isfinite(*y) || std::abs(*x) > kMaxCoordinate ||
        std::abs(*y) > kMaxCoordinate) {
      throw std::runtime_error(
          AtLine(path, line_number,
                 "point " + Quoted(line) + " is not an image position (finite, within 1e6 px)"));
    }
    // .pts coordinates are 1-based (Matlab); avpuppet's are 0-based.
    points.push_back({*x - 1.0, *y - 1.0});
  }

  if (state == State::kHeader) {
    throw std::runtime_error(path.string() + ": not a .pts file (no '{' line)");
  }
  if (state == State::kPoints) throw std::runtime_error(path.string() + ": missing closing '}'");
  if (static_cast<long long>(points.size()) != *declared) {
    throw std::runtime_error(path.string() + ": n_points is " + std::to_string(*declared) +
                             " but the file lists " + std::to_string(points.size()) + " points");
  }
  return points;
}

Shape68 ReadPts(const fs::path& path) {
  const std::vector<Point2> points = ReadPtsPoints(path);
  if (points.size() != static_cast<std::size_t>(kLandmarkCount)) {
    throw std::runtime_error(path.string() + ": expected " + std::to_string(kLandmarkCount) +
                             " points, found " + std::to_string(points.size()));
  }
  Shape68 shape;
  for (int i = 0; i < kLandmarkCount; ++i) shape[i] = points[static_cast<std::size_t>(i)];
  return shape;
}

void WritePts(const fs::path& path, const Shape68& shape) {
  std::string text = "version: 1\nn_points: 68\n{\n";
  text.reserve(text.size() + 30 * kLandmarkCount + 2);
  for (const Point2& p : shape.points) {
    // Six decimals, as menpo writes them: far below any landmark's real precision.
    internal::AppendFixed(text, p.x + 1.0, 6);
    text += ' ';
    internal::AppendFixed(text, p.y + 1.0, 6);
    text += '\n';
  }
  text += "}\n";
  WriteFileAtomically(path, text);
}

}  // namespace avp::io
