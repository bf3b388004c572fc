// The XML of ATI .cal calibration files and of the Net F/T's
// netftapi2.xml, read with pugixml into a small owned tree. pugixml does
// the parsing; this layer keeps the reader strict where pugixml is lenient:
// it rejects DTDs (so no entity can be declared, external or not), entity
// references other than the five predefined ones and numeric character
// references, '<' in attribute values, duplicate attributes, '--' inside
// comments, ']]>' in text, text outside the root and a second root. Every
// error names source:line:column.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lib/common/status.h"

namespace samara::drivers::ati {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // in file order
  std::vector<XmlElement> children;
  std::string text;  ///< character data directly inside, entities decoded
  int line = 0;      ///< where the start tag begins (1-based)
  int column = 0;

  /// nullptr when absent.
  const std::string* Attribute(std::string_view key) const;
  /// First child with this name, nullptr when absent.
  const XmlElement* Child(std::string_view child_name) const;
};

/// Parses one document; returns its root element. kInvalidArgument with
/// "SOURCE:LINE:COL: what" on malformed input. Nesting deeper than
/// `max_depth` is rejected.
Result<XmlElement> ParseXml(std::string_view text, std::string_view source, int max_depth = 64);

/// Trims ASCII whitespace at both ends.
std::string_view TrimXmlSpace(std::string_view s);

/// A decimal number as ATI writes them, read strictly: surrounding XML
/// space aside, std::from_chars must take the whole token and give a finite
/// value. One leading '+' is allowed before a digit or '.', so "+0.5" reads
/// and "+-0.5" (which a strip-the-plus reader turns into -0.5) does not.
/// kInvalidArgument "'TEXT' is not a finite number" otherwise.
Result<double> ParseXmlNumber(std::string_view text);

}  // namespace samara::drivers::ati
