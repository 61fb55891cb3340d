// The one error of the annotation pages' APIs (annotation_api, landmark_api) about an item a
// request names: std::invalid_argument "item '<id>': <what>", the id shortened (ids come from the
// network: the message stays one short line).
#pragma once

#include <stdexcept>
#include <string>

namespace avp::annotate {

[[noreturn]] inline void RejectItem(const std::string& id, const std::string& what) {
  const std::string shown = id.size() > 40 ? id.substr(0, 37) + "..." : id;
  throw std::invalid_argument("item '" + shown + "': " + what);
}

}  // namespace avp::annotate
