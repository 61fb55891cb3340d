// The annotate pages: self-contained HTML documents (style and script inline, nothing fetched
// from the network), served at GET / by AnnotationServer. Their sources are
// annotation_page.html and landmark_page.html beside this header; the build compiles them in.
#pragma once

#include <string_view>

namespace avp::annotate {

// Labels for a selection folder: eyelids and tongue against the avatar.
std::string_view AnnotationPage();
// Landmark corrections for a landmark review folder.
std::string_view LandmarkPage();

}  // namespace avp::annotate
