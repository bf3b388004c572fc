// A small, strict XML reader: enough for ATI .cal calibration files and the
// Net F/T's netftapi2.xml, and no more. It accepts the XML declaration and
// other processing instructions (skipped), comments, CDATA, elements,
// attributes in either quote style, the five predefined entities and
// numeric character references. It rejects DTDs, unknown entities,
// mismatched or unclosed tags, duplicate attributes and text outside the
// root. Every error names source:line:column.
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
/// `max_depth` is rejected (the parser recurses).
Result<XmlElement> ParseXml(std::string_view text, std::string_view source, int max_depth = 64);

/// Trims ASCII whitespace at both ends.
std::string_view TrimXmlSpace(std::string_view s);

}  // namespace samara::drivers::ati
