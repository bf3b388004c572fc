#include "lib/logio/log_export.h"

#include <cctype>
#include <cstdlib>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <utility>

#include <fmt/format.h>

#include "lib/logio/big_endian.h"

namespace samara::logio {
namespace {

namespace fs = std::filesystem;

// The largest element count seen at every array position of a channel: its
// columns. Mirrors LcmValue (struct: one child per member; array: one per
// element, grown to the longest seen).
struct Shape {
  std::vector<Shape> children;
};

void Merge(Shape* shape, const LcmValue& v) {
  if (shape->children.size() < v.children.size()) shape->children.resize(v.children.size());
  for (size_t i = 0; i < v.children.size(); ++i) Merge(&shape->children[i], v.children[i]);
}

struct Channel {
  std::string name;
  const LcmStruct* type = nullptr;
  uint64_t fingerprint = 0;
  uint64_t first_fingerprint = 0;
  uint64_t messages = 0;
  uint64_t undecodable = 0;
  uint64_t rows = 0;
  size_t columns = 0;
  Shape shape;
  bool own_utime = false;  // the type's top-level scalar utime leads the row
  size_t utime_member = 0;
  std::string file;
  std::unique_ptr<PendingFile> pending;  // the CSV under its temporary name
  std::FILE* out = nullptr;
  std::vector<char> buffer;
};

// The constants of `s` named after integer member `m` (PHASE_* for
// `phase`), as (value, lower-case name without the prefix).
std::vector<std::pair<int64_t, std::string>> EnumOf(const LcmStruct& s, const LcmMember& m) {
  std::vector<std::pair<int64_t, std::string>> out;
  if (!m.primitive || !m.dims.empty()) return out;
  switch (*m.primitive) {
    case Primitive::kInt8:
    case Primitive::kInt16:
    case Primitive::kInt32:
    case Primitive::kInt64:
      break;
    default:
      return out;
  }
  std::string prefix;
  for (char ch : m.name) prefix += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  prefix += '_';
  for (const LcmConstant& c : s.constants) {
    if (c.name.size() <= prefix.size() || c.name.compare(0, prefix.size(), prefix) != 0) continue;
    char* end = nullptr;
    const long long value = std::strtoll(c.value.c_str(), &end, 0);
    if (end == c.value.c_str() || *end != '\0') continue;
    std::string name = c.name.substr(prefix.size());
    for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    out.emplace_back(value, std::move(name));
  }
  return out;
}

class Flattener {
 public:
  Flattener(const LcmTypeRegistry& types) : types_(types) {}

  // Walks the type and shape; with `value` emits cells, else column names.
  void Struct(const LcmStruct& s, const Shape& shape, const LcmValue* value,
              const std::string& prefix, std::vector<std::string>* out, size_t skip_member) {
    for (size_t i = 0; i < s.members.size(); ++i) {
      if (i == skip_member) continue;
      const LcmMember& m = s.members[i];
      const Shape& ms = shape.children.size() > i ? shape.children[i] : empty_;
      const LcmValue* mv = value != nullptr && value->children.size() > i ? &value->children[i] : nullptr;
      Member(m, 0, ms, mv, prefix + m.name, out);
      const auto& names = Enum(s, i);
      if (names.empty()) continue;
      if (!emit_values_) {
        out->push_back(prefix + m.name + "_name");
        continue;
      }
      std::string name = mv != nullptr ? "unknown" : "";
      if (mv != nullptr) {
        char* end = nullptr;
        const long long v = std::strtoll(mv->text.c_str(), &end, 10);
        for (const auto& [value_of, n] : names) {
          if (end != mv->text.c_str() && value_of == v) name = n;
        }
      }
      out->push_back(std::move(name));
    }
  }

 private:
  const std::vector<std::pair<int64_t, std::string>>& Enum(const LcmStruct& s, size_t member) {
    auto [it, fresh] = enums_.try_emplace({&s, member});
    if (fresh) it->second = EnumOf(s, s.members[member]);
    return it->second;
  }

  void Member(const LcmMember& m, size_t dim, const Shape& shape, const LcmValue* value,
              const std::string& name, std::vector<std::string>* out) {
    if (dim < m.dims.size()) {
      for (size_t i = 0; i < shape.children.size(); ++i) {
        const LcmValue* ev = value != nullptr && value->children.size() > i ? &value->children[i] : nullptr;
        Member(m, dim + 1, shape.children[i], ev, fmt::format("{}[{}]", name, i), out);
      }
      return;
    }
    if (!m.primitive) {
      Struct(*types_.Find(m.struct_full_name), shape, value, name + ".", out, SIZE_MAX);
      return;
    }
    out->push_back(emit_values_ ? (value != nullptr ? value->text : std::string()) : name);
  }

 public:
  bool emit_values_ = false;

 private:
  const LcmTypeRegistry& types_;
  const Shape empty_;
  std::map<std::pair<const LcmStruct*, size_t>, std::vector<std::pair<int64_t, std::string>>>
      enums_;
};

uint64_t Fingerprint(const LogEvent& e) {
  if (e.data.size() < 8) return 0;
  return LoadBigU64(e.data.data());
}

Result<std::unique_ptr<EventLogReader>> OpenLog(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path + ": no such file");
  auto reader = EventLogReader::Open(path);
  if (!reader.ok()) return reader.status();
  if (fs::is_regular_file(path, ec) && fs::file_size(path, ec) == 0) {
    return InvalidArgumentError(path + ": empty file, not an LCM event log");
  }
  return reader;
}

void WriteLine(Channel& c, const std::vector<std::string>& cells) {
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) line += ',';
    line += cells[i];
  }
  line += '\n';
  std::fwrite(line.data(), 1, line.size(), c.out);
}

}  // namespace

std::string ChannelFileStem(const std::string& channel) {
  constexpr size_t kMaxStem = 100;
  std::string out;
  for (unsigned char ch : channel) {
    if (out.size() >= kMaxStem) break;
    bool keep = std::isalnum(ch) || ch == '_' || ch == '-' || (ch == '.' && !out.empty());
    out += keep ? static_cast<char>(ch) : '_';
  }
  if (out.empty()) out = "_";
  return out;
}

std::string PrintableChannel(const std::string& channel) {
  std::string out;
  for (unsigned char ch : channel) {
    if (ch >= 0x20 && ch < 0x7f && ch != '\\') {
      out += static_cast<char>(ch);
    } else {
      out += fmt::format("\\x{:02x}", ch);
    }
  }
  return out;
}

Result<ExportReport> ExportLog(const ExportOptions& options) {
  const LcmTypeRegistry& types = options.types != nullptr ? *options.types : SamaraTypes();
  ExportReport report;

  // Pass 1: each channel's type and the longest of each variable array.
  auto reader = OpenLog(options.log_path);
  if (!reader.ok()) return reader.status();
  std::vector<Channel> channels;
  std::map<std::string, size_t> index;
  LogEvent e;
  for (;;) {
    Result<bool> more = (*reader)->Next(&e);
    if (!more.ok()) return more.status();
    if (!*more) break;
    if (e.channel == kLcmSelfTestChannel) continue;
    auto [it, fresh] = index.emplace(e.channel, channels.size());
    if (fresh) {
      channels.emplace_back();
      channels.back().name = e.channel;
      channels.back().first_fingerprint = Fingerprint(e);
    }
    Channel& c = channels[it->second];
    ++c.messages;
    const uint64_t fp = Fingerprint(e);
    if (c.type == nullptr) {
      const LcmStruct* t = types.FindByFingerprint(fp);
      if (t == nullptr) continue;
      c.type = t;
      c.fingerprint = fp;
    }
    if (fp != c.fingerprint) {
      ++c.undecodable;
      continue;
    }
    Result<LcmValue> v = DecodeMessage(types, *c.type, e.data.data(), e.data.size());
    if (!v.ok()) {
      ++c.undecodable;
      continue;
    }
    Merge(&c.shape, *v);
  }
  report.read_stats = (*reader)->stats();
  if (report.read_stats.events == 0) {
    return InvalidArgumentError(options.log_path + ": not an LCM event log (no event found)");
  }

  // Output files: names that stay inside out_dir and never collide (also
  // not on a case-insensitive file system).
  std::vector<FileIdentity> inputs = options.inputs;
  if (std::optional<FileIdentity> log = IdentifyFile(options.log_path)) inputs.push_back(*log);
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (!fs::is_directory(options.out_dir, ec)) {
    return InvalidArgumentError(options.out_dir + ": cannot create the output directory");
  }
  std::set<std::string> taken;
  for (Channel& c : channels) {
    if (c.type == nullptr) {
      report.skipped.push_back({c.name, c.first_fingerprint, c.messages});
      continue;
    }
    std::string stem = ChannelFileStem(c.name);
    std::string candidate = stem;
    auto lower = [](std::string s) {
      for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      return s;
    };
    for (int n = 2; taken.count(lower(candidate)) != 0; ++n) candidate = fmt::format("{}__{}", stem, n);
    taken.insert(lower(candidate));
    c.file = (fs::path(options.out_dir) / (candidate + ".csv")).string();
    if (std::optional<FileIdentity> id = IdentifyFile(c.file)) {
      for (const FileIdentity& input : inputs) {
        if (*id == input) {
          return FailedPreconditionError(c.file +
                                         ": is an input of this export (the same file); "
                                         "refusing to write over an input, even with --force");
        }
      }
    }
    if (!options.overwrite && NameExists(c.file)) return ExistsError(c.file);
    const LcmStruct& t = *c.type;
    for (size_t i = 0; i < t.members.size(); ++i) {
      if (t.members[i].name == "utime" && t.members[i].dims.empty() && t.members[i].primitive) {
        c.own_utime = true;
        c.utime_member = i;
      }
    }
  }

  Flattener flat(types);
  std::vector<std::string> cells;
  // Temporary files until every CSV is complete; then each takes its name.
  auto close_all = [&]() -> Status {
    for (Channel& c : channels) {
      c.pending.reset();  // removes the temporary file
      c.out = nullptr;
    }
    return Status::Ok();
  };
  for (Channel& c : channels) {
    if (c.type == nullptr) continue;
    Result<PendingFile> pending = PendingFile::Create(c.file);
    if (!pending.ok()) {
      (void)close_all();
      return pending.status();
    }
    c.pending = std::make_unique<PendingFile>(std::move(pending).value());
    c.out = c.pending->stream();
    if (c.out == nullptr) {
      (void)close_all();
      return InternalError(c.file + ": cannot open a stream");
    }
    c.buffer.resize(1 << 16);
    std::setvbuf(c.out, c.buffer.data(), _IOFBF, c.buffer.size());
    cells.assign(1, "utime");
    flat.emit_values_ = false;
    flat.Struct(*c.type, c.shape, nullptr, "", &cells, c.own_utime ? c.utime_member : SIZE_MAX);
    c.columns = cells.size();
    WriteLine(c, cells);
  }

  // Pass 2: the rows, in log order.
  auto reader2 = OpenLog(options.log_path);
  if (!reader2.ok()) {
    (void)close_all();
    return reader2.status();
  }
  flat.emit_values_ = true;
  for (;;) {
    Result<bool> more = (*reader2)->Next(&e);
    if (!more.ok()) {
      (void)close_all();
      return more.status();
    }
    if (!*more) break;
    if (e.channel == kLcmSelfTestChannel) continue;
    Channel& c = channels[index.at(e.channel)];
    if (c.type == nullptr || Fingerprint(e) != c.fingerprint) continue;
    Result<LcmValue> v = DecodeMessage(types, *c.type, e.data.data(), e.data.size());
    if (!v.ok()) continue;
    cells.clear();
    cells.push_back(c.own_utime ? v->children[c.utime_member].text : std::to_string(e.timestamp_us));
    flat.Struct(*c.type, c.shape, &*v, "", &cells, c.own_utime ? c.utime_member : SIZE_MAX);
    WriteLine(c, cells);
    ++c.rows;
  }
  for (Channel& c : channels) {
    if (c.out != nullptr && std::ferror(c.out)) {
      Status s = DataLossError(fmt::format("{}: write failed", c.file));
      (void)close_all();
      return s;
    }
  }
  const ExistingOutput existing =
      options.overwrite ? ExistingOutput::kReplace : ExistingOutput::kRefuse;
  for (Channel& c : channels) {
    if (c.pending == nullptr) continue;
    c.out = nullptr;
    Status s = c.pending->Commit(existing);
    c.pending.reset();
    if (!s.ok()) {
      (void)close_all();
      return s;
    }
  }
  for (Channel& c : channels) {
    if (c.type == nullptr) continue;
    report.exported.push_back({c.name, c.type->full_name(), c.file, c.rows, c.undecodable, c.columns});
  }
  return report;
}

}  // namespace samara::logio
