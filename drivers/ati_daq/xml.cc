#include "drivers/ati_daq/xml.h"

#include <cstdint>

#include <fmt/format.h>

namespace samara::drivers::ati {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool IsNameStart(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' ||
         static_cast<unsigned char>(c) >= 0x80;
}
bool IsNameChar(char c) {
  return IsNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}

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

class Parser {
 public:
  Parser(std::string_view text, std::string_view source, int max_depth)
      : s_(text), source_(source), max_depth_(max_depth) {}

  Result<XmlElement> ParseDocument() {
    // A UTF-8 byte-order mark is allowed before anything else.
    if (s_.substr(0, 3) == "\xEF\xBB\xBF") Advance(3);
    SAMARA_RETURN_IF_ERROR(SkipMisc());
    if (AtEnd()) return Error("no root element");
    if (Peek() != '<') return Error("text before the root element");
    XmlElement root;
    SAMARA_RETURN_IF_ERROR(ParseElement(&root, 1));
    SAMARA_RETURN_IF_ERROR(SkipMisc());
    if (!AtEnd()) return Error("content after the root element");
    return root;
  }

 private:
  bool AtEnd() const { return pos_ >= s_.size(); }
  char Peek(size_t ahead = 0) const { return pos_ + ahead < s_.size() ? s_[pos_ + ahead] : '\0'; }
  bool StartsWith(std::string_view t) const { return s_.substr(pos_, t.size()) == t; }
  void Advance(size_t n = 1) {
    for (size_t i = 0; i < n && pos_ < s_.size(); ++i, ++pos_) {
      if (s_[pos_] == '\n') {
        ++line_;
        col_ = 1;
      } else {
        ++col_;
      }
    }
  }
  void SkipSpace() {
    while (!AtEnd() && IsSpace(Peek())) Advance();
  }
  Status Error(std::string_view what) const { return ErrorAt(line_, col_, what); }
  Status ErrorAt(int line, int col, std::string_view what) const {
    return InvalidArgumentError(fmt::format("{}:{}:{}: {}", source_, line, col, what));
  }

  // Whitespace, comments and processing instructions between top-level items.
  Status SkipMisc() {
    for (;;) {
      SkipSpace();
      if (StartsWith("<!--")) {
        SAMARA_RETURN_IF_ERROR(SkipComment());
      } else if (StartsWith("<?")) {
        SAMARA_RETURN_IF_ERROR(SkipProcessingInstruction());
      } else if (StartsWith("<!")) {
        return Error("DTDs and declarations are not supported");
      } else {
        return Status::Ok();
      }
    }
  }

  Status SkipComment() {
    const int line = line_, col = col_;
    Advance(4);
    const size_t end = s_.find("--", pos_);
    if (end == std::string_view::npos) return ErrorAt(line, col, "unterminated comment");
    Advance(end - pos_);
    if (!StartsWith("-->")) return Error("'--' inside a comment");
    Advance(3);
    return Status::Ok();
  }

  Status SkipProcessingInstruction() {
    const int line = line_, col = col_;
    Advance(2);
    if (AtEnd() || !IsNameStart(Peek())) return Error("processing instruction without a target");
    const size_t end = s_.find("?>", pos_);
    if (end == std::string_view::npos) {
      return ErrorAt(line, col, "unterminated processing instruction");
    }
    Advance(end + 2 - pos_);
    return Status::Ok();
  }

  Result<std::string> ParseName(std::string_view what) {
    if (AtEnd() || !IsNameStart(Peek())) {
      return Error(fmt::format("expected {} name", what));
    }
    const size_t start = pos_;
    while (!AtEnd() && IsNameChar(Peek())) Advance();
    return std::string(s_.substr(start, pos_ - start));
  }

  // At '&': decodes one reference into out.
  Status ParseReference(std::string* out) {
    const int line = line_, col = col_;
    const size_t semi = s_.find(';', pos_);
    if (semi == std::string_view::npos || semi - pos_ > 12) {
      return ErrorAt(line, col, "'&' does not start an entity (write &amp;)");
    }
    const std::string_view ref = s_.substr(pos_ + 1, semi - pos_ - 1);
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
      std::string_view digits = ref.substr(hex ? 2 : 1);
      if (digits.empty()) return ErrorAt(line, col, "empty character reference");
      uint32_t cp = 0;
      for (char c : digits) {
        int d;
        if (c >= '0' && c <= '9') {
          d = c - '0';
        } else if (hex && c >= 'a' && c <= 'f') {
          d = c - 'a' + 10;
        } else if (hex && c >= 'A' && c <= 'F') {
          d = c - 'A' + 10;
        } else {
          return ErrorAt(line, col, fmt::format("bad character reference '&{};'", ref));
        }
        cp = cp * (hex ? 16 : 10) + static_cast<uint32_t>(d);
        if (cp > 0x10FFFF) break;
      }
      if (cp == 0 || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
        return ErrorAt(line, col, fmt::format("character reference '&{};' is not a character", ref));
      }
      AppendUtf8(cp, out);
    } else {
      return ErrorAt(line, col, fmt::format("unknown entity '&{};'", ref));
    }
    Advance(semi + 1 - pos_);
    return Status::Ok();
  }

  Status ParseAttributeValue(std::string* out) {
    const char quote = Peek();
    if (quote != '"' && quote != '\'') return Error("attribute value must be quoted");
    const int line = line_, col = col_;
    Advance();
    for (;;) {
      if (AtEnd()) return ErrorAt(line, col, "unterminated attribute value");
      const char c = Peek();
      if (c == quote) {
        Advance();
        return Status::Ok();
      }
      if (c == '<') return Error("'<' inside an attribute value");
      if (c == '&') {
        SAMARA_RETURN_IF_ERROR(ParseReference(out));
        continue;
      }
      out->push_back(c);
      Advance();
    }
  }

  Status ParseElement(XmlElement* el, int depth) {
    if (depth > max_depth_) return Error(fmt::format("elements nested deeper than {}", max_depth_));
    el->line = line_;
    el->column = col_;
    Advance();  // '<'
    auto name = ParseName("element");
    if (!name.ok()) return name.status();
    el->name = std::move(*name);
    for (;;) {
      const bool had_space = !AtEnd() && IsSpace(Peek());
      SkipSpace();
      if (AtEnd()) return ErrorAt(el->line, el->column, fmt::format("unterminated <{}> tag", el->name));
      if (StartsWith("/>")) {
        Advance(2);
        return Status::Ok();
      }
      if (Peek() == '>') {
        Advance();
        break;
      }
      if (!had_space) return Error("expected whitespace between attributes");
      const int aline = line_, acol = col_;
      auto key = ParseName("attribute");
      if (!key.ok()) return key.status();
      if (el->Attribute(*key) != nullptr) {
        return ErrorAt(aline, acol, fmt::format("duplicate attribute '{}'", *key));
      }
      SkipSpace();
      if (Peek() != '=') return Error(fmt::format("expected '=' after attribute '{}'", *key));
      Advance();
      SkipSpace();
      std::string value;
      SAMARA_RETURN_IF_ERROR(ParseAttributeValue(&value));
      el->attributes.emplace_back(std::move(*key), std::move(value));
    }
    // Content.
    for (;;) {
      if (AtEnd()) {
        return ErrorAt(el->line, el->column, fmt::format("<{}> is never closed", el->name));
      }
      const char c = Peek();
      if (c == '<') {
        if (StartsWith("</")) {
          const int cline = line_, ccol = col_;
          Advance(2);
          auto closing = ParseName("closing tag");
          if (!closing.ok()) return closing.status();
          if (*closing != el->name) {
            return ErrorAt(cline, ccol,
                           fmt::format("</{}> closes <{}> opened at {}:{}", *closing, el->name,
                                       el->line, el->column));
          }
          SkipSpace();
          if (Peek() != '>') return Error("expected '>'");
          Advance();
          return Status::Ok();
        }
        if (StartsWith("<!--")) {
          SAMARA_RETURN_IF_ERROR(SkipComment());
        } else if (StartsWith("<![CDATA[")) {
          const int line = line_, col = col_;
          const size_t end = s_.find("]]>", pos_ + 9);
          if (end == std::string_view::npos) return ErrorAt(line, col, "unterminated CDATA");
          el->text.append(s_.substr(pos_ + 9, end - pos_ - 9));
          Advance(end + 3 - pos_);
        } else if (StartsWith("<?")) {
          SAMARA_RETURN_IF_ERROR(SkipProcessingInstruction());
        } else if (StartsWith("<!")) {
          return Error("declarations are not allowed inside elements");
        } else {
          el->children.emplace_back();
          SAMARA_RETURN_IF_ERROR(ParseElement(&el->children.back(), depth + 1));
        }
      } else if (c == '&') {
        SAMARA_RETURN_IF_ERROR(ParseReference(&el->text));
      } else {
        if (c == '>' && pos_ >= 2 && s_.substr(pos_ - 2, 2) == "]]") {
          return Error("']]>' in text");
        }
        el->text.push_back(c);
        Advance();
      }
    }
  }

  std::string_view s_;
  std::string_view source_;
  int max_depth_;
  size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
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

Result<XmlElement> ParseXml(std::string_view text, std::string_view source, int max_depth) {
  return Parser(text, source, max_depth).ParseDocument();
}

}  // namespace samara::drivers::ati
