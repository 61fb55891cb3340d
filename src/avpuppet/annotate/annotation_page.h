// The annotation page: one self-contained HTML document (style and script inline, nothing
// fetched from the network), served at GET / by AnnotationServer. Its source is
// annotation_page.html beside this header; the build compiles it in.
#pragma once

#include <string_view>

namespace avp::annotate {

std::string_view AnnotationPage();

}  // namespace avp::annotate
