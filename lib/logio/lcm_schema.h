// The LCM type language, parsed at run time, so a log can be decoded and
// flattened generically: export stays correct when a type changes, and the
// fingerprints are computed exactly as lcm-gen computes them.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lib/common/status.h"

namespace samara::logio {

enum class Primitive { kInt8, kInt16, kInt32, kInt64, kByte, kFloat, kDouble, kString, kBoolean };

// One array dimension: a literal size, or the name of an earlier integer
// member of the same struct that holds it.
struct LcmDimension {
  bool variable = false;
  int64_t size = 0;          // when !variable
  std::string size_member;   // when variable
  std::string text;          // as written, which is what the hash covers
};

struct LcmMember {
  std::string name;
  std::string type_name;              // as written: "double", "pkg.t", "t"
  std::optional<Primitive> primitive;  // nullopt for a struct member
  std::string struct_full_name;        // "pkg.t" when a struct
  std::vector<LcmDimension> dims;
};

struct LcmConstant {
  std::string type_name;
  std::string name;
  std::string value;
};

struct LcmStruct {
  std::string package;
  std::string name;
  std::string full_name() const { return package.empty() ? name : package + "." + name; }
  std::vector<LcmMember> members;
  std::vector<LcmConstant> constants;
  int64_t base_hash = 0;  // lcm-gen's per-struct hash, before member types
};

// Parses one .lcm file (may hold several structs). Errors name file:line:col.
Result<std::vector<LcmStruct>> ParseLcmSource(const std::string& text, const std::string& file_name);

// A set of types whose member types all resolve; fingerprints and decoding.
class LcmTypeRegistry {
 public:
  // Adds types; InvalidArgument on a duplicate, an unknown member type, a
  // variable dimension naming no earlier integer member, or a recursive type.
  Status Add(const std::vector<LcmStruct>& types);
  const LcmStruct* Find(const std::string& full_name) const;
  // The 8-byte value lcm-gen's getHash() returns (and that starts every message).
  uint64_t Fingerprint(const std::string& full_name) const;
  const LcmStruct* FindByFingerprint(uint64_t fingerprint) const;
  std::vector<std::string> TypeNames() const;

 private:
  uint64_t ComputeHash(const LcmStruct& s, std::vector<const LcmStruct*>& parents) const;
  std::map<std::string, LcmStruct> types_;
  std::map<std::string, uint64_t> fingerprints_;
  std::map<uint64_t, std::string> by_fingerprint_;
};

// The samara types of lcmtypes/, embedded in the binary at build time.
const LcmTypeRegistry& SamaraTypes();

namespace internal {
struct EmbeddedLcmSource {
  const char* name;  // file name, e.g. "force_torque_t.lcm"; nullptr ends the table
  const char* text;
};
extern const EmbeddedLcmSource kEmbeddedLcmSources[];  // generated at build time
}  // namespace internal

// A decoded value: a primitive (kept as its exact textual CSV form), a
// struct (children = members in order) or an array (children = elements).
struct LcmValue {
  enum class Kind { kPrimitive, kStruct, kArray } kind = Kind::kPrimitive;
  std::string text;
  std::vector<LcmValue> children;
};

// Decodes a whole message (fingerprint first). DataLoss if it is short or
// does not match `type`; never reads past `size`.
Result<LcmValue> DecodeMessage(const LcmTypeRegistry& registry, const LcmStruct& type,
                               const uint8_t* data, size_t size);

// Formats a CSV cell per docs/cli.md: RFC 4180 quoting when needed.
std::string CsvQuote(const std::string& s);

}  // namespace samara::logio
