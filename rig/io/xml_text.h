#pragma once
// Text for XML and HTML: one escaping function for every page and figure the rig writes (the
// report's SVG figures and pages, the history plots).
#include <string>

namespace rig::io {

/// Escapes &, <, >, " and ' for XML/HTML text and attribute values.
std::string xml_escape(const std::string& text);

}  // namespace rig::io
