#include "lib/logio/lcm_schema.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <functional>
#include <set>

#include <fmt/format.h>

#include "lib/logio/big_endian.h"

namespace samara::logio {
namespace {

const std::map<std::string, Primitive>& PrimitiveNames() {
  static const std::map<std::string, Primitive> kNames = {
      {"int8_t", Primitive::kInt8},   {"int16_t", Primitive::kInt16},
      {"int32_t", Primitive::kInt32}, {"int64_t", Primitive::kInt64},
      {"byte", Primitive::kByte},     {"float", Primitive::kFloat},
      {"double", Primitive::kDouble}, {"string", Primitive::kString},
      {"boolean", Primitive::kBoolean}};
  return kNames;
}

bool IsIntegerPrimitive(Primitive p) {
  return p == Primitive::kInt8 || p == Primitive::kInt16 || p == Primitive::kInt32 ||
         p == Primitive::kInt64;
}

// lcm-gen's hash step (lcmgen.c): signed 64-bit, arithmetic right shift,
// and the byte added as a signed char.
int64_t HashUpdate(int64_t v, char c) {
  uint64_t u = static_cast<uint64_t>(v);
  return static_cast<int64_t>(((u << 8) ^ static_cast<uint64_t>(v >> 55)) +
                              static_cast<uint64_t>(static_cast<int64_t>(c)));
}
int64_t HashString(int64_t v, const std::string& s) {
  v = HashUpdate(v, static_cast<char>(s.size()));
  for (char c : s) v = HashUpdate(v, c);
  return v;
}

struct Token {
  enum class Kind { kIdent, kNumber, kPunct, kEnd } kind = Kind::kEnd;
  std::string text;
  int line = 1, column = 1;
};

class Lexer {
 public:
  Lexer(const std::string& text, const std::string& file) : text_(text), file_(file) {}

  Result<Token> Next() {
    SkipSpaceAndComments();
    if (!error_.ok()) return error_;
    Token t;
    t.line = line_;
    t.column = column_;
    if (pos_ >= text_.size()) return t;
    char c = text_[pos_];
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      t.kind = Token::Kind::kIdent;
      while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
                                     text_[pos_] == '_' || text_[pos_] == '.')) {
        t.text += Advance();
      }
    } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+') {
      t.kind = Token::Kind::kNumber;
      t.text += Advance();
      while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
                                     text_[pos_] == '.' ||
                                     ((text_[pos_] == '-' || text_[pos_] == '+') &&
                                      (t.text.back() == 'e' || t.text.back() == 'E')))) {
        t.text += Advance();
      }
    } else if (std::strchr("{}[];,=", c) != nullptr) {
      t.kind = Token::Kind::kPunct;
      t.text = std::string(1, Advance());
    } else {
      return Error(t, fmt::format("unexpected character '{}'",
                                  std::isprint(static_cast<unsigned char>(c))
                                      ? std::string(1, c)
                                      : fmt::format("\\x{:02x}", static_cast<unsigned char>(c))));
    }
    return t;
  }

  Status Error(const Token& at, const std::string& what) const {
    return InvalidArgumentError(fmt::format("{}:{}:{}: {}", file_, at.line, at.column, what));
  }

 private:
  char Advance() {
    char c = text_[pos_++];
    if (c == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    return c;
  }
  void SkipSpaceAndComments() {
    while (pos_ < text_.size()) {
      char c = text_[pos_];
      if (std::isspace(static_cast<unsigned char>(c))) {
        Advance();
      } else if (text_.compare(pos_, 2, "//") == 0) {
        while (pos_ < text_.size() && text_[pos_] != '\n') Advance();
      } else if (text_.compare(pos_, 2, "/*") == 0) {
        Token at{Token::Kind::kEnd, "", line_, column_};
        Advance();
        Advance();
        while (pos_ < text_.size() && text_.compare(pos_, 2, "*/") != 0) Advance();
        if (pos_ >= text_.size()) {
          error_ = Error(at, "unterminated comment");
          return;
        }
        Advance();
        Advance();
      } else {
        return;
      }
    }
  }

  const std::string& text_;
  const std::string& file_;
  size_t pos_ = 0;
  int line_ = 1, column_ = 1;
  Status error_;
};

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& file) : lex_(text, file) {}

  Result<std::vector<LcmStruct>> Parse() {
    SAMARA_RETURN_IF_ERROR(Advance());
    std::vector<LcmStruct> out;
    while (tok_.kind != Token::Kind::kEnd) {
      if (IsWord("package")) {
        SAMARA_RETURN_IF_ERROR(Advance());
        if (tok_.kind != Token::Kind::kIdent) return lex_.Error(tok_, "expected a package name");
        package_ = tok_.text;
        SAMARA_RETURN_IF_ERROR(Advance());
        SAMARA_RETURN_IF_ERROR(Expect(";"));
      } else if (IsWord("struct")) {
        Result<LcmStruct> s = ParseStruct();
        if (!s.ok()) return s.status();
        out.push_back(std::move(s).value());
      } else {
        return lex_.Error(tok_, "expected 'package' or 'struct', got '" + tok_.text + "'");
      }
    }
    if (out.empty()) return lex_.Error(tok_, "no struct defined");
    return out;
  }

 private:
  bool IsWord(const char* w) const { return tok_.kind == Token::Kind::kIdent && tok_.text == w; }
  bool IsPunct(const char* p) const { return tok_.kind == Token::Kind::kPunct && tok_.text == p; }
  Status Advance() {
    Result<Token> t = lex_.Next();
    if (!t.ok()) return t.status();
    tok_ = std::move(t).value();
    return Status::Ok();
  }
  Status Expect(const char* p) {
    if (!IsPunct(p)) {
      return lex_.Error(tok_, fmt::format("expected '{}', got '{}'", p,
                                          tok_.kind == Token::Kind::kEnd ? "end of file" : tok_.text));
    }
    return Advance();
  }
  Result<std::string> ExpectName(const char* what) {
    if (tok_.kind != Token::Kind::kIdent || !IsIdentifier(tok_.text)) {
      return lex_.Error(tok_, fmt::format("expected {}, got '{}'", what, tok_.text));
    }
    std::string s = tok_.text;
    SAMARA_RETURN_IF_ERROR(Advance());
    return s;
  }

  Result<LcmStruct> ParseStruct() {
    SAMARA_RETURN_IF_ERROR(Advance());  // "struct"
    LcmStruct s;
    s.package = package_;
    Result<std::string> name = ExpectName("a struct name");
    if (!name.ok()) return name.status();
    s.name = *name;
    SAMARA_RETURN_IF_ERROR(Expect("{"));
    std::set<std::string> names;
    while (!IsPunct("}")) {
      if (tok_.kind == Token::Kind::kEnd) return lex_.Error(tok_, "expected '}' before end of file");
      if (IsWord("const")) {
        SAMARA_RETURN_IF_ERROR(Advance());
        Token type_tok = tok_;
        if (tok_.kind != Token::Kind::kIdent || PrimitiveNames().count(tok_.text) == 0 ||
            tok_.text == "string" || tok_.text == "boolean" || tok_.text == "byte") {
          return lex_.Error(tok_, "a constant must have a numeric primitive type");
        }
        std::string type = tok_.text;
        SAMARA_RETURN_IF_ERROR(Advance());
        for (;;) {
          Token at = tok_;
          Result<std::string> cname = ExpectName("a constant name");
          if (!cname.ok()) return cname.status();
          if (!names.insert(*cname).second) return lex_.Error(at, "duplicate name '" + *cname + "'");
          SAMARA_RETURN_IF_ERROR(Expect("="));
          if (tok_.kind != Token::Kind::kNumber) return lex_.Error(tok_, "expected a number");
          s.constants.push_back({type, *cname, tok_.text});
          SAMARA_RETURN_IF_ERROR(Advance());
          if (IsPunct(",")) {
            SAMARA_RETURN_IF_ERROR(Advance());
            continue;
          }
          break;
        }
        SAMARA_RETURN_IF_ERROR(Expect(";"));
        continue;
      }
      if (tok_.kind != Token::Kind::kIdent) return lex_.Error(tok_, "expected a member type");
      Token type_tok = tok_;
      std::string type = tok_.text;
      SAMARA_RETURN_IF_ERROR(Advance());
      for (;;) {
        Token at = tok_;
        Result<std::string> mname = ExpectName("a member name");
        if (!mname.ok()) return mname.status();
        if (!names.insert(*mname).second) return lex_.Error(at, "duplicate name '" + *mname + "'");
        LcmMember m;
        m.name = *mname;
        m.type_name = type;
        if (auto it = PrimitiveNames().find(type); it != PrimitiveNames().end()) {
          m.primitive = it->second;
        } else {
          if (type.front() == '.' || type.back() == '.' || type.find("..") != std::string::npos) {
            return lex_.Error(type_tok, "bad type name '" + type + "'");
          }
          m.struct_full_name = type.find('.') != std::string::npos || package_.empty()
                                   ? type
                                   : package_ + "." + type;
        }
        while (IsPunct("[")) {
          SAMARA_RETURN_IF_ERROR(Advance());
          LcmDimension d;
          d.text = tok_.text;
          if (tok_.kind == Token::Kind::kNumber) {
            errno = 0;
            char* end = nullptr;
            long long v = std::strtoll(tok_.text.c_str(), &end, 10);
            if (*end != '\0' || errno != 0 || v < 0 || v > (1 << 24)) {
              return lex_.Error(tok_, "array size must be an integer in [0, 2^24]");
            }
            d.size = v;
          } else if (tok_.kind == Token::Kind::kIdent && IsIdentifier(tok_.text)) {
            auto it = std::find_if(s.members.begin(), s.members.end(),
                                   [&](const LcmMember& p) { return p.name == tok_.text; });
            if (it == s.members.end() || !it->primitive || !IsIntegerPrimitive(*it->primitive) ||
                !it->dims.empty()) {
              return lex_.Error(tok_, "array size '" + tok_.text +
                                          "' must name an earlier scalar integer member");
            }
            d.variable = true;
            d.size_member = tok_.text;
          } else {
            return lex_.Error(tok_, "expected an array size");
          }
          SAMARA_RETURN_IF_ERROR(Advance());
          SAMARA_RETURN_IF_ERROR(Expect("]"));
          m.dims.push_back(std::move(d));
          if (m.dims.size() > 16) return lex_.Error(at, "too many array dimensions");
        }
        s.members.push_back(std::move(m));
        if (IsPunct(",")) {
          SAMARA_RETURN_IF_ERROR(Advance());
          continue;
        }
        break;
      }
      SAMARA_RETURN_IF_ERROR(Expect(";"));
    }
    SAMARA_RETURN_IF_ERROR(Advance());  // "}"
    if (IsPunct(";")) SAMARA_RETURN_IF_ERROR(Advance());

    int64_t hash = 0x12345678;
    for (const LcmMember& m : s.members) {
      hash = HashString(hash, m.name);
      if (m.primitive) hash = HashString(hash, m.type_name);
      hash = HashUpdate(hash, static_cast<char>(m.dims.size()));
      for (const LcmDimension& d : m.dims) {
        hash = HashUpdate(hash, d.variable ? 1 : 0);
        hash = HashString(hash, d.text);
      }
    }
    s.base_hash = hash;
    return s;
  }

  Lexer lex_;
  Token tok_;
  std::string package_;
};

}  // namespace

const LcmTypeRegistry& SamaraTypes() {
  static const LcmTypeRegistry* registry = [] {
    auto* r = new LcmTypeRegistry;
    for (const internal::EmbeddedLcmSource* e = internal::kEmbeddedLcmSources; e->name != nullptr;
         ++e) {
      // The sources are the build's own lcmtypes/, which lcm-gen accepted:
      // a failure here is a bug in this parser, not bad input.
      Result<std::vector<LcmStruct>> types = ParseLcmSource(e->text, e->name);
      Status s = types.ok() ? r->Add(*types) : types.status();
      if (!s.ok()) {
        std::fprintf(stderr, "samara: embedded lcmtypes: %s\n", s.ToString().c_str());
        std::abort();
      }
    }
    return r;
  }();
  return *registry;
}

Result<std::vector<LcmStruct>> ParseLcmSource(const std::string& text, const std::string& file_name) {
  return Parser(text, file_name).Parse();
}

Status LcmTypeRegistry::Add(const std::vector<LcmStruct>& types) {
  std::map<std::string, LcmStruct> merged = types_;
  for (const LcmStruct& s : types) {
    if (!merged.emplace(s.full_name(), s).second) {
      return InvalidArgumentError("type " + s.full_name() + " is defined twice");
    }
  }
  for (const auto& [name, s] : merged) {
    for (const LcmMember& m : s.members) {
      if (!m.primitive && merged.count(m.struct_full_name) == 0) {
        return InvalidArgumentError(fmt::format("{}.{}: unknown type '{}'", name, m.name, m.type_name));
      }
    }
  }
  // A struct that contains itself (directly or not) has no finite encoding.
  std::map<std::string, int> state;  // 1 visiting, 2 done
  std::function<bool(const std::string&)> cyclic = [&](const std::string& n) {
    int& st = state[n];
    if (st == 1) return true;
    if (st == 2) return false;
    st = 1;
    for (const LcmMember& m : merged.at(n).members) {
      if (!m.primitive && cyclic(m.struct_full_name)) return true;
    }
    state[n] = 2;
    return false;
  };
  for (const auto& [name, s] : merged) {
    if (cyclic(name)) return InvalidArgumentError("type " + name + " contains itself");
  }
  types_ = std::move(merged);
  by_fingerprint_.clear();
  fingerprints_.clear();
  for (const auto& [name, s] : types_) {
    std::vector<const LcmStruct*> parents;
    uint64_t fp = ComputeHash(s, parents);
    fingerprints_[name] = fp;
    by_fingerprint_[fp] = name;
  }
  return Status::Ok();
}

const LcmStruct* LcmTypeRegistry::Find(const std::string& full_name) const {
  auto it = types_.find(full_name);
  return it == types_.end() ? nullptr : &it->second;
}

uint64_t LcmTypeRegistry::ComputeHash(const LcmStruct& s,
                                      std::vector<const LcmStruct*>& parents) const {
  // As the generated _computeHash(): 0 for a type already on the path, else
  // the base hash plus each struct member's hash, rotated left by one.
  if (std::find(parents.begin(), parents.end(), &s) != parents.end()) return 0;
  parents.push_back(&s);
  uint64_t hash = static_cast<uint64_t>(s.base_hash);
  for (const LcmMember& m : s.members) {
    if (!m.primitive) hash += ComputeHash(types_.at(m.struct_full_name), parents);
  }
  parents.pop_back();
  return (hash << 1) + ((hash >> 63) & 1);
}

uint64_t LcmTypeRegistry::Fingerprint(const std::string& full_name) const {
  auto it = fingerprints_.find(full_name);
  return it == fingerprints_.end() ? 0 : it->second;
}

const LcmStruct* LcmTypeRegistry::FindByFingerprint(uint64_t fingerprint) const {
  auto it = by_fingerprint_.find(fingerprint);
  return it == by_fingerprint_.end() ? nullptr : Find(it->second);
}

std::vector<std::string> LcmTypeRegistry::TypeNames() const {
  std::vector<std::string> out;
  for (const auto& [name, s] : types_) out.push_back(name);
  return out;
}

std::string CsvQuote(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

namespace {

std::string Printf(const char* format, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

class Decoder {
 public:
  Decoder(const LcmTypeRegistry& reg, const uint8_t* data, size_t size)
      : reg_(reg), p_(data), end_(data + size) {}

  Status Struct(const LcmStruct& s, LcmValue* out, int depth) {
    if (depth > 64) return DataLossError("types nested too deeply");
    out->kind = LcmValue::Kind::kStruct;
    out->children.resize(s.members.size());
    std::map<std::string, int64_t> ints;
    for (size_t i = 0; i < s.members.size(); ++i) {
      const LcmMember& m = s.members[i];
      std::vector<int64_t> sizes;
      for (const LcmDimension& d : m.dims) {
        int64_t n = d.variable ? ints.at(d.size_member) : d.size;
        if (n < 0) return DataLossError(fmt::format("{}: negative array size {}", m.name, n));
        sizes.push_back(n);
      }
      SAMARA_RETURN_IF_ERROR(Array(m, sizes, 0, &out->children[i], depth, &ints));
    }
    return Status::Ok();
  }

 private:
  Status Need(size_t n, const std::string& what) {
    if (static_cast<size_t>(end_ - p_) < n) {
      return DataLossError(fmt::format("message cut short in '{}'", what));
    }
    return Status::Ok();
  }
  uint64_t Big(int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 8) | *p_++;
    return v;
  }

  Status Array(const LcmMember& m, const std::vector<int64_t>& sizes, size_t dim, LcmValue* out,
               int depth, std::map<std::string, int64_t>* ints) {
    if (dim == sizes.size()) return Element(m, out, depth, ints);
    out->kind = LcmValue::Kind::kArray;
    // Every element takes at least one byte, except structs without members:
    // cap what a corrupt size may make us allocate.
    const int64_t n = sizes[dim];
    if (n > (end_ - p_) && n > 4096) {
      return DataLossError(fmt::format("{}: array of {} cannot fit in the message", m.name, n));
    }
    out->children.resize(static_cast<size_t>(n));
    for (auto& c : out->children) SAMARA_RETURN_IF_ERROR(Array(m, sizes, dim + 1, &c, depth, ints));
    return Status::Ok();
  }

  Status Element(const LcmMember& m, LcmValue* out, int depth,
                 std::map<std::string, int64_t>* ints) {
    if (!m.primitive) return Struct(*reg_.Find(m.struct_full_name), out, depth + 1);
    out->kind = LcmValue::Kind::kPrimitive;
    int64_t iv = 0;
    switch (*m.primitive) {
      case Primitive::kInt8:
        SAMARA_RETURN_IF_ERROR(Need(1, m.name));
        iv = static_cast<int8_t>(Big(1));
        out->text = std::to_string(iv);
        break;
      case Primitive::kInt16:
        SAMARA_RETURN_IF_ERROR(Need(2, m.name));
        iv = static_cast<int16_t>(Big(2));
        out->text = std::to_string(iv);
        break;
      case Primitive::kInt32:
        SAMARA_RETURN_IF_ERROR(Need(4, m.name));
        iv = static_cast<int32_t>(Big(4));
        out->text = std::to_string(iv);
        break;
      case Primitive::kInt64:
        SAMARA_RETURN_IF_ERROR(Need(8, m.name));
        iv = static_cast<int64_t>(Big(8));
        out->text = std::to_string(iv);
        break;
      case Primitive::kByte:
        SAMARA_RETURN_IF_ERROR(Need(1, m.name));
        out->text = std::to_string(Big(1));
        break;
      case Primitive::kBoolean:
        SAMARA_RETURN_IF_ERROR(Need(1, m.name));
        out->text = Big(1) != 0 ? "1" : "0";
        break;
      case Primitive::kFloat: {
        SAMARA_RETURN_IF_ERROR(Need(4, m.name));
        uint32_t bits = static_cast<uint32_t>(Big(4));
        float f;
        std::memcpy(&f, &bits, 4);
        out->text = Printf("%.9g", f);
        break;
      }
      case Primitive::kDouble: {
        SAMARA_RETURN_IF_ERROR(Need(8, m.name));
        uint64_t bits = Big(8);
        double d;
        std::memcpy(&d, &bits, 8);
        out->text = Printf("%.17g", d);
        break;
      }
      case Primitive::kString: {
        SAMARA_RETURN_IF_ERROR(Need(4, m.name));
        int32_t len = static_cast<int32_t>(Big(4));
        if (len < 1) return DataLossError(fmt::format("{}: bad string length {}", m.name, len));
        SAMARA_RETURN_IF_ERROR(Need(static_cast<size_t>(len), m.name));
        std::string s(reinterpret_cast<const char*>(p_), static_cast<size_t>(len - 1));
        p_ += len;
        // A C string stops at its NUL, as LCM's C decoder reads it.
        if (auto nul = s.find('\0'); nul != std::string::npos) s.resize(nul);
        out->text = CsvQuote(s);
        break;
      }
    }
    if (m.dims.empty() && IsIntegerPrimitive(*m.primitive)) (*ints)[m.name] = iv;
    return Status::Ok();
  }

  const LcmTypeRegistry& reg_;
  const uint8_t* p_;
  const uint8_t* end_;
};

}  // namespace

Result<LcmValue> DecodeMessage(const LcmTypeRegistry& registry, const LcmStruct& type,
                               const uint8_t* data, size_t size) {
  if (size < 8) return DataLossError("message shorter than its fingerprint");
  const uint64_t fp = LoadBigU64(data);
  if (fp != registry.Fingerprint(type.full_name())) {
    return DataLossError(fmt::format("fingerprint {:016x} is not {}'s", fp, type.full_name()));
  }
  LcmValue v;
  Decoder d(registry, data + 8, size - 8);
  SAMARA_RETURN_IF_ERROR(d.Struct(type, &v, 0));
  return v;
}

}  // namespace samara::logio
