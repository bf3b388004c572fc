#include "drivers/ati/common/xml.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <pugixml.hpp>
#include <tuple>

namespace samara::drivers::ati {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

void AppendUtf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

class Reader {
 public:
  Reader(std::string_view text, std::string_view source, int max_depth)
      : text_(text), source_(source), max_depth_(max_depth) {}

  Result<XmlElement> Read() {
    // The buffer is parsed without entity expansion: pugixml leaves an
    // unknown reference as text, so the references are decoded (and the
    // unknown ones refused) below, where their position is known.
    constexpr unsigned kOptions = (pugi::parse_default & ~pugi::parse_escapes) |
                                  pugi::parse_doctype | pugi::parse_comments | pugi::parse_fragment;
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed =
        doc.load_buffer(text_.data(), text_.size(), kOptions, pugi::encoding_utf8);
    if (!parsed) {
      return ErrorAt(static_cast<size_t>(std::max<ptrdiff_t>(parsed.offset, 0)),
                     Describe(parsed.status));
    }
    pugi::xml_node root;
    for (pugi::xml_node n : doc.children()) {
      switch (n.type()) {
        case pugi::node_doctype:
          return ErrorAt(Markup(n), "DTDs and entity declarations are not supported");
        case pugi::node_comment:
          SAMARA_RETURN_IF_ERROR(CheckComment(n));
          break;
        case pugi::node_pcdata:
        case pugi::node_cdata:
          if (std::string_view(n.value()).find_first_not_of(" \t\r\n") != std::string_view::npos) {
            return ErrorAt(Markup(n), root ? "content after the root element"
                                           : "text before the root element");
          }
          break;
        case pugi::node_element:
          if (root) return ErrorAt(Markup(n), "content after the root element (a second root)");
          root = n;
          break;
        default:  // the XML declaration, processing instructions
          break;
      }
    }
    if (!root) return ErrorAt(0, "no root element");
    XmlElement out;
    SAMARA_RETURN_IF_ERROR(Convert(root, 1, &out));
    return out;
  }

 private:
  static std::string Describe(pugi::xml_parse_status status) {
    switch (status) {
      case pugi::status_end_element_mismatch:
        return "start and end tags do not match (an element is never closed, or closed by "
               "another name)";
      case pugi::status_bad_attribute:
        return "malformed attribute (values must be quoted, attributes separated by whitespace)";
      case pugi::status_bad_comment:
        return "unterminated comment";
      case pugi::status_bad_cdata:
        return "unterminated CDATA section";
      case pugi::status_bad_pi:
        return "malformed processing instruction or XML declaration";
      case pugi::status_bad_doctype:
        return "malformed DTD (DTDs are not supported)";
      case pugi::status_unrecognized_tag:
        return "not a tag: expected an element name";
      case pugi::status_bad_start_element:
        return "malformed start tag";
      case pugi::status_bad_end_element:
        return "malformed end tag";
      case pugi::status_bad_pcdata:
        return "malformed text";
      case pugi::status_no_document_element:
        return "no root element";
      default: {
        pugi::xml_parse_result r;
        r.status = status;
        return r.description();
      }
    }
  }

  // Where a node's markup starts: pugixml gives the offset of an element's
  // name and of a comment's or CDATA's content.
  size_t Markup(const pugi::xml_node& n) const {
    const ptrdiff_t at = n.offset_debug();
    if (at < 0) return 0;
    const size_t back = n.type() == pugi::node_element   ? 1
                        : n.type() == pugi::node_comment ? 4
                        : n.type() == pugi::node_cdata   ? 9
                                                         : 0;
    if (n.type() == pugi::node_doctype) {
      // The offset points into the declaration: walk back to its '<'.
      size_t p = static_cast<size_t>(at);
      while (p > 0 && text_[p] != '<') --p;
      return p;
    }
    return static_cast<size_t>(at) >= back ? static_cast<size_t>(at) - back : 0;
  }

  // 1-based line and column of a byte offset.
  std::pair<int, int> LineColumn(size_t offset) const {
    offset = std::min(offset, text_.size());
    int line = 1, col = 1;
    for (size_t i = 0; i < offset; ++i) {
      if (text_[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    return {line, col};
  }

  Status ErrorAt(size_t offset, std::string_view what) const {
    const auto [line, col] = LineColumn(offset);
    return InvalidArgumentError(fmt::format("{}:{}:{}: {}", source_, line, col, what));
  }

  Status CheckComment(const pugi::xml_node& n) const {
    const std::string_view v = n.value();
    if (v.find("--") != std::string_view::npos || (!v.empty() && v.back() == '-')) {
      return ErrorAt(Markup(n), "'--' inside a comment");
    }
    return Status::Ok();
  }

  // Decodes the predefined entities and character references of raw text;
  // `at` is where the text's node starts, for the message.
  Status Decode(std::string_view raw, size_t at, std::string* out) const {
    for (size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '&') {
        out->push_back(raw[i]);
        continue;
      }
      const size_t semi = raw.find(';', i);
      if (semi == std::string_view::npos || semi - i > 12) {
        return ErrorAt(at, "'&' does not start an entity reference (write &amp;)");
      }
      const std::string_view ref = raw.substr(i + 1, semi - i - 1);
      if (ref == "lt") {
        out->push_back('<');
      } else if (ref == "gt") {
        out->push_back('>');
      } else if (ref == "amp") {
        out->push_back('&');
      } else if (ref == "quot") {
        out->push_back('"');
      } else if (ref == "apos") {
        out->push_back('\'');
      } else if (ref.size() >= 2 && ref[0] == '#') {
        const bool hex = ref[1] == 'x';
        const std::string_view digits = ref.substr(hex ? 2 : 1);
        uint32_t cp = 0;
        bool ok = !digits.empty();
        for (char c : digits) {
          const int d = c >= '0' && c <= '9'          ? c - '0'
                        : hex && c >= 'a' && c <= 'f' ? c - 'a' + 10
                        : hex && c >= 'A' && c <= 'F' ? c - 'A' + 10
                                                      : -1;
          if (d < 0) ok = false;
          if (!ok || cp > 0x10FFFF) break;
          cp = cp * (hex ? 16 : 10) + static_cast<uint32_t>(d);
        }
        if (!ok) return ErrorAt(at, fmt::format("bad character reference '&{};'", ref));
        if (cp == 0 || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
          return ErrorAt(at, fmt::format("character reference '&{};' is not a character", ref));
        }
        AppendUtf8(cp, out);
      } else {
        return ErrorAt(at, fmt::format("unknown entity '&{};' (only the five predefined ones "
                                       "and character references are allowed)",
                                       ref));
      }
      i = semi;
    }
    return Status::Ok();
  }

  Status Convert(const pugi::xml_node& n, int depth, XmlElement* el) const {
    const size_t at = Markup(n);
    if (depth > max_depth_)
      return ErrorAt(at, fmt::format("elements nested deeper than {}", max_depth_));
    std::tie(el->line, el->column) = LineColumn(at);
    el->name = n.name();
    for (pugi::xml_attribute a : n.attributes()) {
      const std::string_view raw = a.value();
      if (raw.find('<') != std::string_view::npos) {
        return ErrorAt(at, fmt::format("'<' inside the value of attribute '{}'", a.name()));
      }
      if (el->Attribute(a.name()) != nullptr) {
        return ErrorAt(at, fmt::format("duplicate attribute '{}'", a.name()));
      }
      std::string value;
      SAMARA_RETURN_IF_ERROR(Decode(raw, at, &value));
      el->attributes.emplace_back(a.name(), std::move(value));
    }
    for (pugi::xml_node c : n.children()) {
      switch (c.type()) {
        case pugi::node_element:
          el->children.emplace_back();
          SAMARA_RETURN_IF_ERROR(Convert(c, depth + 1, &el->children.back()));
          break;
        case pugi::node_pcdata: {
          const std::string_view raw = c.value();
          if (raw.find("]]>") != std::string_view::npos) return ErrorAt(Markup(c), "']]>' in text");
          SAMARA_RETURN_IF_ERROR(Decode(raw, Markup(c), &el->text));
          break;
        }
        case pugi::node_cdata:
          el->text += c.value();
          break;
        case pugi::node_comment:
          SAMARA_RETURN_IF_ERROR(CheckComment(c));
          break;
        case pugi::node_doctype:
          return ErrorAt(Markup(c), "DTDs and entity declarations are not supported");
        default:
          break;
      }
    }
    return Status::Ok();
  }

  std::string_view text_;
  std::string_view source_;
  int max_depth_;
};

}  // namespace

const std::string* XmlElement::Attribute(std::string_view key) const {
  for (const auto& [k, v] : attributes) {
    if (k == key) return &v;
  }
  return nullptr;
}

const XmlElement* XmlElement::Child(std::string_view child_name) const {
  for (const auto& c : children) {
    if (c.name == child_name) return &c;
  }
  return nullptr;
}

std::string_view TrimXmlSpace(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

Result<double> ParseXmlNumber(std::string_view text) {
  const std::string_view token = TrimXmlSpace(text);
  std::string_view digits = token;
  // from_chars takes no '+'; only one, and only before the number itself.
  if (!digits.empty() && digits.front() == '+') {
    digits.remove_prefix(1);
    if (digits.empty() || !(digits.front() == '.' || (digits.front() >= '0' && digits.front() <= '9'))) {
      return InvalidArgumentError(fmt::format("'{}' is not a finite number", token));
    }
  }
  double v = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() ||
      !std::isfinite(v)) {
    return InvalidArgumentError(fmt::format("'{}' is not a finite number", token));
  }
  return v;
}

Result<XmlElement> ParseXml(std::string_view text, std::string_view source, int max_depth) {
  return Reader(text, source, max_depth).Read();
}

}  // namespace samara::drivers::ati
