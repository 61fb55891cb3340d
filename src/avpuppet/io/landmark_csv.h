// Per-frame landmark tables in OpenFace's column naming, one row per frame:
//   frame, timestamp, confidence, success, x_0..x_67, y_0..y_67,
//   face_box_x, face_box_y, face_box_w, face_box_h, box_source
// Coordinates are 0-based pixels. Frames with success = 0 have empty landmark and box cells:
// no invented points. `frame` is 0-based; `timestamp` in seconds. `box_source` is
// "detected", "tracked" or empty.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <vector>

#include "avpuppet/core/types.h"

namespace avp::io {

// Streams rows to a CSV file. The file appears under its final name only on Commit(); a writer
// destroyed without Commit() removes its temporary file, so a crash or an error never leaves a
// half-written table that looks complete.
class LandmarkCsvWriter {
 public:
  // Opens PartialPath(path) (core/atomic_file.h, same folder) for writing and writes the header.
  // Throws std::runtime_error if it cannot be created.
  explicit LandmarkCsvWriter(std::filesystem::path path);
  ~LandmarkCsvWriter();
  LandmarkCsvWriter(const LandmarkCsvWriter&) = delete;
  LandmarkCsvWriter& operator=(const LandmarkCsvWriter&) = delete;

  void Write(const TrackRecord& record);
  // Flushes, closes and renames the temporary file to `path`. Throws on I/O failure.
  void Commit();

 private:
  struct Impl;
  Impl* impl_;
};

// Writes a whole table atomically.
void WriteLandmarkCsv(const std::filesystem::path& path, const std::vector<TrackRecord>& records);

// Reads a table written by LandmarkCsvWriter, or by OpenFace's FeatureExtraction (extra columns
// are ignored, OpenFace's " x_0" style leading spaces are accepted). Throws std::runtime_error
// naming the file and line on missing columns or malformed numbers.
// A table with a face_id column is taken to be OpenFace's: its 1-based frame numbers are made
// 0-based, rows with face_id != 0 are skipped (one face per frame), the box columns may be
// absent (face_box stays empty, box_source kNone). Landmark cells of success = 0 rows are
// never read.
std::vector<TrackRecord> ReadLandmarkCsv(const std::filesystem::path& path);

}  // namespace avp::io
