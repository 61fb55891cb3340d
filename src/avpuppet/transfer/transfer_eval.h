// The round trip that says whether the avatar moves as the speaker moved, the way a lip-reader
// would judge it: track the speaker's video, drive the avatar with it and render it (front view,
// framed like the speaker), track the render with the same tracker, and compare the two faces
// frame by frame (face_measures.h).
//
// Per clip: Pearson's r of inner-lip opening, mouth width, jaw drop, lip-corner lift, brow raise
// and eyelid closure, and the
// lag (avatar frames after the speaker's) at the best r of the opening. With a GRID word
// alignment:
//  - levels: each face's opening is read on its own scale in the clip, 0 at its 2nd percentile
//    (its most closed) and 1 at its 95th, because the tracker reads shut lips differently on a
//    speaker and on an avatar (dlib's inner-lip points on a speaker's shut lips stay about a third
//    of the 95th-percentile opening apart; an avatar's meet);
//  - closures: a face's lips are closed where its level is below `closed_fraction`. Of the b/p/m
//    words (eval::ClassifyGridWord) in which the
//    speaker's lips close, the share in which the avatar's close too (a bilabial word is searched
//    from one frame before its acoustic start, as in eval/closure_eval.h); of the other words
//    (labiodentals aside), searched in their interior, in which the speaker's do not close, the
//    share in which the avatar's do (false closures);
//  - the leading silence: each face's mean level there;
//  - the same closures judged by the pixels instead (`pixel_closures`): a face's lips are shut
//    in a frame whose mouth interior (face_measures.h) is at most `shut_interior`, and in a word
//    where any frame of the window is, on both faces alike. The tracked inner-lip points stay
//    apart on a pressed /b/ whose pixels show shut lips, on a speaker as on a painted avatar.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "avpuppet/io/grid_align.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/puppet/render_job.h"
#include "avpuppet/tracking/track_video.h"
#include "avpuppet/transfer/face_measures.h"

namespace avp::transfer {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct TransferClip {
  std::filesystem::path video;
  std::filesystem::path align;  // GRID .align; empty: none
};

struct TransferOptions {
  // The avatar, its mapping and manipulations (source, audio, side_by_side and
  // frame_like_speaker are set per clip).
  puppet::RenderJobOptions render;
  // Frame the avatar like the speaker (the render the speaker's size, the face at the speaker's
  // scale and place), so the tracker meets both faces alike; else render.width x render.height.
  bool frame_like_speaker = true;
  pipeline::ParamsOptions params;  // the speaker's model (null: calibrated on each clip)
  tracking::TrackingOptions tracking;
  double closed_fraction = 0.25;       // closed: level (see above) below this
  double shut_interior = 0.05;         // pixel closures: interior at most this
  int max_lag = 4;                     // frames either side searched for the best r
  std::filesystem::path keep_renders;  // a folder to keep the avatar videos in; empty: none kept
  std::filesystem::path sheet;         // PNG contact sheet of mouths at the speaker's closures
  std::function<void(const std::string& clip, int done, int total)> progress;
  std::function<bool()> cancelled;  // polled between clips and per rendered frame

  std::string Check() const;  // empty if valid, else a one-line reason
};

struct MeasureScore {
  double r = kNaN;       // at lag 0
  double best_r = kNaN;  // the largest r over lags -max_lag..max_lag
  int best_lag = 0;      // frames the avatar trails the speaker by at best_r
};

struct ClosureCounts {
  int bilabial_words = 0;  // b/p/m words searched
  int speaker_closed = 0;  // of them, the speaker's lips close
  int both_closed = 0;     // of those, the avatar's close too
  int other_words = 0;     // other words in which the speaker's lips stay apart
  int false_closed = 0;    // of those, the avatar's close
  double HitRate() const { return speaker_closed ? double(both_closed) / speaker_closed : kNaN; }
  double FalseRate() const { return other_words ? double(false_closed) / other_words : kNaN; }
  void Add(const ClosureCounts& o);
};

struct ClipTransfer {
  std::string name;  // the video's stem
  double fps = 25.0;
  std::vector<FaceMeasures> speaker, avatar;  // one per frame
  std::vector<io::AlignedWord> words;         // empty without an alignment
  int faces_both = 0;                         // frames where both faces were found
  MeasureScore opening, width, jaw, corners, brows, eyelid;
  ClosureCounts closures, pixel_closures;
  // Each face's 2nd and 95th percentile opening: its levels 0 and 1.
  double speaker_p2 = kNaN, speaker_p95 = kNaN, avatar_p2 = kNaN, avatar_p95 = kNaN;
  // Mean level in the leading silence; NaN without an alignment.
  double silence_speaker = kNaN, silence_avatar = kNaN;
  // Per b/p/m word the speaker closes in, its most closed frame (a frame two words share, once).
  std::vector<int> closure_frames;
};

struct TransferReport {
  std::vector<ClipTransfer> clips;
  // r over the frames of all clips together, and the per-clip r averaged (Fisher z).
  MeasureScore opening, width, jaw, corners, brows, eyelid;
  double mean_r_opening = kNaN, mean_r_width = kNaN, mean_r_jaw = kNaN, mean_r_corners = kNaN,
         mean_r_brows = kNaN, mean_r_eyelid = kNaN;
  ClosureCounts closures, pixel_closures;
  double silence_speaker = kNaN, silence_avatar = kNaN;  // means over clips with an alignment
  std::string avatar;                                    // the avatar's name
  double seconds = 0.0;                                  // wall time
};

// Runs the round trip on every clip. Throws std::invalid_argument for bad options and
// std::runtime_error (one line, naming the clip) for a clip that cannot be read, has no face, or
// whose render the tracker loses entirely; std::runtime_error("interrupted") when cancelled.
TransferReport EvaluateTransfer(const std::vector<TransferClip>& clips,
                                const TransferOptions& options);

// Scores one clip's two measure tracks (and words, where given): what EvaluateTransfer does
// after the round trip. Exposed for tests and for tracks made elsewhere.
ClipTransfer CompareFaces(std::string name, std::vector<FaceMeasures> speaker,
                          std::vector<FaceMeasures> avatar, std::vector<io::AlignedWord> words,
                          double fps, const TransferOptions& options);
// Fills the report's pooled figures from its clips.
void PoolClips(TransferReport& report, const TransferOptions& options);

// frame,time_s,speaker_face,avatar_face,speaker_opening,avatar_opening,... one row per frame, the
// word of the alignment (or empty) last.
std::string ClipCsv(const ClipTransfer& clip);
// The printed summary: per clip one line, then the pooled figures.
std::string FormatTransferReport(const TransferReport& report);

}  // namespace avp::transfer
