// Escaping text for markup: the SVG figures (XML 1.0) and the report page (HTML5) use one
// function, so a label, a session name or a note reads the same in both.
#pragma once

#include <string>
#include <string_view>

namespace fhc::plot {

/// & < > " ' as character references (' as &#39;, valid in XML and HTML alike); control
/// characters other than tab and newline, which XML 1.0 does not allow, as a space. UTF-8
/// passes through unchanged.
std::string EscapeMarkup(std::string_view text);

}  // namespace fhc::plot
