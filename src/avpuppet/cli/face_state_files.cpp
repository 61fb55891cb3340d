#include "avpuppet/cli/face_state_files.h"

#include <algorithm>

#include "avpuppet/cli/tracking_flags.h"

namespace avp::cli {

void FaceStateFileFlags::Add(CLI::App& c) {
  c.add_option("--arkit-csv", csv,
               "Also write the face state as a Live Link Face CSV (Timecode, BlendShapeCount, "
               "the 52 ARKit blendshapes, head and eye yaw/pitch/roll in radians)");
  c.add_option("--arkit-jsonl", jsonl,
               "Also write the face state as JSON lines: one object per frame with time, "
               "blendshapes by ARKit name, head, gaze and tongue");
}

void FaceStateFileFlags::CheckWritable() const {
  if (!csv.empty()) cli::CheckWritable(csv);
  if (!jsonl.empty()) cli::CheckWritable(jsonl);
}

FaceStateFiles::FaceStateFiles(const FaceStateFileFlags& flags, double fps) {
  if (!flags.csv.empty()) csv_.emplace(flags.csv, fps > 0 ? fps : 25.0);
  if (!flags.jsonl.empty()) jsonl_.emplace(flags.jsonl);
}

void FaceStateFiles::Write(const articulatory::ParamsRecord& record, const FaceState& state) {
  const double time_s = std::max(0.0, record.timestamp_s);
  if (csv_) csv_->Write(time_s, state);
  if (jsonl_) jsonl_->Write(record.frame, time_s, record.success, state);
}

void FaceStateFiles::Commit() {
  if (csv_) csv_->Commit();
  if (jsonl_) jsonl_->Commit();
}

}  // namespace avp::cli
