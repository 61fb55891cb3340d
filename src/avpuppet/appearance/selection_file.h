// The per-speaker training workflow's files. `avpuppet select-frames` writes a selection folder:
//
//   selection.json     what was selected: feature options, inputs, and per item its region,
//                      source frame, crop image and DCT coefficients (never edited by hand)
//   annotations.json   the labels to fill in (`avpuppet annotate` edits it): eyelid closure for
//                      eye items, pre-filled from the landmarks; tongue TB, TD, TTV, TTH for
//                      mouth items, empty until a person sets them; or "not_visible": true
//                      where a person could not tell
//   crops/ID.png       each item's crop with some context, for people
//   contact_sheet.png  all crops on one page, labelled with their ids
//
// annotations.json carries the digest of the selection it belongs to, so labels cannot be
// trained against another selection by mistake.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/appearance/features.h"
#include "avpuppet/core/face_controls.h"

namespace avp::appearance {

// Tongue labels are a TongueShape (JH follows the jaw), named by TongueShape::kChannels: Badin's
// units, about -3..3.
constexpr double kTongueLabelLimit = 3.0;  // labels must lie within +-3

struct SelectionItem {
  std::string id;  // "eye_l-007", "mouth-031": unique, also the crop's file stem
  Region region = Region::kMouth;
  std::string input;  // the video as given to select-frames
  int frame = 0;      // index in that input
  double timestamp_s = 0.0;
  std::string crop;                       // relative to the folder: "crops/mouth-031.png"
  std::vector<float> coefficients;        // the region's DCT features
  std::optional<double> landmark_eyelid;  // eyes: closure estimated from the lid landmarks
};

struct Selection {
  FeatureOptions features;
  std::vector<std::string> inputs;
  int frames_considered = 0;  // frames with a face, over all inputs
  std::vector<SelectionItem> items;
  std::string digest;  // of selection.json's content; set by Read/WriteSelection

  const SelectionItem* Find(const std::string& id) const;
};

// One item's label. Eye items have `eyelid` (0 open as at rest .. 1 closed); mouth items have
// `tongue`; or neither, with `not_visible`: a person could not tell (closed lips hide the
// tongue, a hand the eye), and the item is left out of training. `source` says who set it:
// "landmarks" (automatic) or "person".
struct Label {
  std::optional<double> eyelid;
  std::optional<TongueShape> tongue;
  std::string source;
  bool not_visible = false;
};

struct Annotations {
  std::string selection_digest;
  std::map<std::string, Label> labels;  // by item id; items without a label are absent
};

// Reads `dir`/selection.json. Throws std::runtime_error naming the file for a missing or
// malformed file, a wrong format or version, duplicate ids, or coefficient counts that do not
// match the feature options.
Selection ReadSelection(const std::filesystem::path& dir);
// Writes `dir`/selection.json atomically and sets selection->digest.
void WriteSelection(const std::filesystem::path& dir, Selection* selection);

// Reads `dir`/annotations.json and checks it against `selection`: the digest, every id known,
// eyelid labels only on eye items and within 0..1, tongue labels only on mouth items and
// within +-kTongueLabelLimit. Throws std::runtime_error naming the file and the item.
Annotations ReadAnnotations(const std::filesystem::path& dir, const Selection& selection);
// Validates as above, then writes `dir`/annotations.json atomically.
void WriteAnnotations(const std::filesystem::path& dir, const Selection& selection,
                      const Annotations& annotations);

}  // namespace avp::appearance
