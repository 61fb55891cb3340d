// --arkit-csv and --arkit-jsonl, as params and puppet take them: the face state of every frame
// as a Live Link Face CSV and as JSON lines (io/arkit_files.h), written under temporary names
// and renamed only by Commit(), so a failed or interrupted command leaves neither.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/core/face_state.h"
#include "avpuppet/io/arkit_files.h"

namespace avp::cli {

struct FaceStateFileFlags {
  std::string csv;    // --arkit-csv: Live Link Face CSV; empty: none
  std::string jsonl;  // --arkit-jsonl: JSON lines; empty: none

  void Add(CLI::App& c);
  bool any() const { return !csv.empty() || !jsonl.empty(); }
  // CheckWritable on each one given: before any work.
  void CheckWritable() const;
};

class FaceStateFiles {
 public:
  // Opens the files asked for; `fps`: the frames' rate, for the CSV's timecode.
  FaceStateFiles(const FaceStateFileFlags& flags, double fps);
  // One frame: its number, time and whether it had a face come from `record`.
  void Write(const articulatory::ParamsRecord& record, const FaceState& state);
  void Commit();

 private:
  std::optional<io::LiveLinkFaceCsvWriter> csv_;
  std::optional<io::FaceStateJsonlWriter> jsonl_;
};

}  // namespace avp::cli
