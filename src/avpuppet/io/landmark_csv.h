// Per-frame landmark tables in OpenFace's column naming, one row per frame:
//   frame, face_id, timestamp, confidence, success, x_0..x_67, y_0..y_67,
//   face_box_x, face_box_y, face_box_w, face_box_h, box_source
// Coordinates are 0-based pixels. Frames with success = 0 have empty landmark and box cells:
// no invented points. `frame` is 0-based; `face_id` always 0 (one face per frame, as OpenFace's
// FeatureExtraction); `timestamp` in seconds. `box_source` is "detected", "tracked" or empty.
// LandmarkCsvColumns() lists every column with its unit; docs/formats.md is the same for people.
//
// Beside the table, its sidecar (table_sidecar.h: "clip.csv" -> "clip.csv.json", format
// "avpuppet-track-sidecar") records what a later step needs and the cells cannot say: the video's
// frame size and frame rate, and the camera `avpuppet params` computes the head pose with.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/core/types.h"
#include "avpuppet/io/table_sidecar.h"

namespace avp::io {

inline constexpr const char* kTrackSidecarFormat = "avpuppet-track-sidecar";
inline constexpr int kTrackSidecarVersion = 1;

// A pinhole camera of the tracked frames, in their pixels (x right, y down, 0-based).
struct PinholeCamera {
  double focal_px = 0.0;  // > 0
  double cx = 0.0;        // principal point
  double cy = 0.0;
  std::string focal_rule;  // how focal_px was chosen, in words; "" when not said
};

// What a track's sidecar records about the video the table came from. 0 or empty: unknown.
struct TrackMetadata {
  std::string source;       // the input as given to `track` ("camera 0" for a webcam)
  std::string description;  // the decoder's summary, e.g. "mpeg1video 360x288 25 fps"
  int width = 0;            // frame size, px
  int height = 0;
  double fps = 0.0;         // frames per second of the table's rows (the video's, or --fps)
  double native_fps = 0.0;  // the video's own frame rate
  // The camera to compute the head pose with (`avpuppet params`): what the video gives when it
  // is tracked and fitted in one go, so that a table and its video give the same pose.
  std::optional<PinholeCamera> camera;
};

// The table's columns in order, with their units.
const std::vector<ColumnDoc>& LandmarkCsvColumns();

// Streams rows to a CSV file. The file (and its sidecar) appears under its final name only on
// Commit(); a writer destroyed without Commit() removes its temporary file, so a crash or an
// error never leaves a half-written table that looks complete.
class LandmarkCsvWriter {
 public:
  // Opens PartialPath(path) (core/atomic_file.h, same folder) for writing and writes the header.
  // Throws std::runtime_error if it cannot be created.
  explicit LandmarkCsvWriter(std::filesystem::path path);
  ~LandmarkCsvWriter();
  LandmarkCsvWriter(const LandmarkCsvWriter&) = delete;
  LandmarkCsvWriter& operator=(const LandmarkCsvWriter&) = delete;

  void Write(const TrackRecord& record);
  // Writes the sidecar with `metadata` (and every column's unit), then renames the table and the
  // sidecar into place. Throws on I/O failure, leaving neither.
  void Commit(const TrackMetadata& metadata = {});

 private:
  struct Impl;
  Impl* impl_;
};

// Writes a whole table (and its sidecar) atomically.
void WriteLandmarkCsv(const std::filesystem::path& path, const std::vector<TrackRecord>& records,
                      const TrackMetadata& metadata = {});

// A table as read, with what its sidecar says.
struct LandmarkTable {
  std::vector<TrackRecord> records;
  bool openface = false;                  // read as OpenFace's (its 1-based frames made 0-based)
  std::optional<TrackMetadata> metadata;  // the sidecar's, when there is one and it is this table's
  std::string notice;  // one line: why a sidecar beside the table was not used; "" if none
};

// Reads a table written by LandmarkCsvWriter (today's, or one from before face_id and the
// sidecar), or by OpenFace's FeatureExtraction (extra columns are ignored, OpenFace's " x_0"
// style leading spaces are accepted), and its sidecar. Throws std::runtime_error naming the file
// and line on missing columns or malformed numbers, and naming the sidecar when it is not valid.
// Which kind a table is: with its sidecar, avpuppet's; otherwise avpuppet's if it has a
// box_source column (OpenFace never writes one) or no face_id, OpenFace's if it has face_id but
// no box_source. OpenFace's 1-based frame numbers are made 0-based and its box columns may be
// absent (face_box stays empty, box_source kNone); avpuppet's must have them. Either way rows
// with face_id != 0 are skipped (one face per frame), and landmark cells of success = 0 rows are
// never read. A parameter table (`avpuppet params`: a jaw1 column) is refused, naming the file.
LandmarkTable ReadLandmarkTable(const std::filesystem::path& path);

// ReadLandmarkTable's records alone.
std::vector<TrackRecord> ReadLandmarkCsv(const std::filesystem::path& path);

}  // namespace avp::io
