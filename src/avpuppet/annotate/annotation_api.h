// What the annotation page and the server say to each other, as JSON text: the selection with
// its current labels (GET /api/selection) and label updates (POST /api/labels). Kept apart from
// the HTTP server so the rules - which labels fit which item, the allowed ranges, who set a
// label - are tested without sockets.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "avpuppet/appearance/selection_file.h"

namespace avp::annotate {

// The source the page's labels carry (selection_file.h: "landmarks" or "person").
inline constexpr const char* kPersonSource = "person";

// Items whose label was set (or confirmed) by a person: what "k of N labelled" counts. Labels
// pre-filled from the landmarks do not count until a person saves them.
int PersonLabelCount(const appearance::Annotations& annotations);

// The page's view of the selection:
//   {"folder", "digest", "total", "labelled", "tongue_limit",
//    "items": [{"id", "region", "input", "frame", "timestamp_s", "crop_url",
//               "label": null | {"eyelid" | "tongue_tb", "tongue_td", "tongue_ttv",
//                                "tongue_tth", "source"},
//               "landmark_eyelid": number | null}]}
// in the selection's order. `folder` is shown to the annotator only.
std::string SelectionJson(const appearance::Selection& selection,
                          const appearance::Annotations& annotations, const std::string& folder);

// The labels of `ids` as {id: label} JSON, label as in SelectionJson (null if absent).
std::string LabelsJson(const appearance::Annotations& annotations,
                       const std::vector<std::string>& ids);

// Merges a POST /api/labels body, {"ID": {"eyelid": x}} for eye items or
// {"ID": {"tongue_tb": a, "tongue_td": b, "tongue_ttv": c, "tongue_tth": d}} for mouth items
// (all four), into `annotations`, marking each label's source "person". Returns the ids set,
// sorted.
//
// Requires: `annotations` belongs to `selection`. All or nothing: on any error `annotations` is
// left as it was and std::invalid_argument is thrown with a one-line message naming the item
// (malformed JSON, an unknown id, a key that does not fit the item's region, a missing tongue
// value, a value that is not a number or outside 0..1 / +-kTongueLabelLimit).
std::vector<std::string> ApplyLabelUpdates(const appearance::Selection& selection,
                                           std::string_view body,
                                           appearance::Annotations* annotations);

}  // namespace avp::annotate
