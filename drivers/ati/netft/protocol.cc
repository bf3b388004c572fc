#include "drivers/ati/netft/protocol.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "drivers/ati/common/units.h"
#include "drivers/ati/common/xml.h"

namespace samara::drivers::netft {
namespace {

void PutU16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v);
}
void PutU32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}
uint16_t GetU16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
uint32_t GetU32(const uint8_t* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) |
         (static_cast<uint32_t>(p[2]) << 8) | static_cast<uint32_t>(p[3]);
}

uint64_t LowMask(uint64_t n) { return n >= 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1; }

}  // namespace

std::array<uint8_t, kRdtRequestBytes> EncodeRdtRequest(const RdtRequest& request) {
  std::array<uint8_t, kRdtRequestBytes> out{};
  PutU16(&out[0], kRdtHeader);
  PutU16(&out[2], static_cast<uint16_t>(request.command));
  PutU32(&out[4], request.sample_count);
  return out;
}

Result<RdtRequest> DecodeRdtRequest(std::span<const uint8_t> bytes) {
  if (bytes.size() != kRdtRequestBytes) {
    return InvalidArgumentError(fmt::format("RDT request of {} bytes, expected 8", bytes.size()));
  }
  if (GetU16(&bytes[0]) != kRdtHeader) {
    return InvalidArgumentError(
        fmt::format("RDT request header 0x{:04x}, expected 0x1234", GetU16(&bytes[0])));
  }
  RdtRequest r;
  r.command = static_cast<RdtCommand>(GetU16(&bytes[2]));
  r.sample_count = GetU32(&bytes[4]);
  return r;
}

std::array<uint8_t, kRdtRecordBytes> EncodeRdtRecord(const RdtRecord& record) {
  std::array<uint8_t, kRdtRecordBytes> out{};
  PutU32(&out[0], record.rdt_sequence);
  PutU32(&out[4], record.ft_sequence);
  PutU32(&out[8], record.status);
  for (int i = 0; i < 6; ++i) PutU32(&out[12 + 4 * i], static_cast<uint32_t>(record.counts[i]));
  return out;
}

Status DecodeRdtRecords(std::span<const uint8_t> datagram, std::vector<RdtRecord>* out) {
  if (datagram.empty() || datagram.size() % kRdtRecordBytes != 0) {
    return InvalidArgumentError(fmt::format(
        "RDT datagram of {} bytes is not a whole number of 36-byte records", datagram.size()));
  }
  for (size_t off = 0; off < datagram.size(); off += kRdtRecordBytes) {
    const uint8_t* p = datagram.data() + off;
    RdtRecord r;
    r.rdt_sequence = GetU32(p);
    r.ft_sequence = GetU32(p + 4);
    r.status = GetU32(p + 8);
    for (int i = 0; i < 6; ++i) r.counts[i] = static_cast<int32_t>(GetU32(p + 12 + 4 * i));
    out->push_back(r);
  }
  return Status::Ok();
}

SequenceTracker::Verdict SequenceTracker::Observe(uint32_t seq) {
  if (!started_) {
    started_ = true;
    newest_ = seq;
    missing_ = 0;
    return Verdict::kInOrder;
  }
  const int32_t diff = static_cast<int32_t>(seq - newest_);  // modular: wrap-safe
  if (diff > 0) {
    const uint64_t lost = static_cast<uint64_t>(diff) - 1;
    dropped_ += lost;
    missing_ = (diff >= kWindow ? 0 : missing_ << diff) | LowMask(lost);
    newest_ = seq;
    return Verdict::kInOrder;
  }
  if (diff == 0) {
    ++duplicates_;
    return Verdict::kDuplicate;
  }
  const int64_t back = -static_cast<int64_t>(diff);
  if (back > kWindow) {
    ++restarts_;
    newest_ = seq;
    missing_ = 0;
    return Verdict::kRestart;
  }
  const uint64_t bit = uint64_t{1} << (back - 1);
  if (missing_ & bit) {
    missing_ &= ~bit;
    --dropped_;
    ++reordered_;
    return Verdict::kReordered;
  }
  ++duplicates_;
  return Verdict::kDuplicate;
}

StatusSeverity ClassifyStatus(uint32_t status) {
  if (status == 0) return StatusSeverity::kHealthy;
  if (status == kMonitorConditionWarning) return StatusSeverity::kWarning;
  return StatusSeverity::kSerious;
}

std::string DescribeStatus(uint32_t status) {
  if (status == 0) return "0x00000000 (healthy)";
  if (status == kMonitorConditionWarning) return "0x80010000 (monitor-condition warning)";
  std::string names;
  uint32_t rest = status;
  for (const auto& b : kStatusBits) {
    if (status & b.mask) {
      names += (names.empty() ? "" : ", ") + std::string(b.name);
      rest &= ~b.mask;
    }
  }
  for (int i = 31; i >= 0; --i) {
    if (rest & (1u << i))
      names += fmt::format("{}bit 0x{:08x}", names.empty() ? "" : ", ", 1u << i);
  }
  return fmt::format("0x{:08x} ({})", status, names);
}

std::array<uint8_t, kCalInfoRequestBytes> EncodeCalInfoRequest() {
  std::array<uint8_t, kCalInfoRequestBytes> out{};
  out[0] = 1;  // READCALINFO
  return out;
}

Status CheckCalInfoRequest(std::span<const uint8_t> bytes) {
  if (bytes.size() != kCalInfoRequestBytes) {
    return InvalidArgumentError(fmt::format("TCP command of {} bytes, expected 20", bytes.size()));
  }
  if (bytes[0] != 1) {
    return InvalidArgumentError(
        fmt::format("TCP command byte {}, expected 1 (READCALINFO)", bytes[0]));
  }
  return Status::Ok();
}

std::array<uint8_t, kCalInfoReplyBytes> EncodeCalInfoReply(const CalInfo& info) {
  std::array<uint8_t, kCalInfoReplyBytes> out{};
  PutU16(&out[0], kRdtHeader);
  out[2] = info.force_units;
  out[3] = info.torque_units;
  PutU32(&out[4], info.counts_per_force);
  PutU32(&out[8], info.counts_per_torque);
  for (int i = 0; i < 6; ++i) PutU16(&out[12 + 2 * i], info.scale_factors[i]);
  return out;
}

Result<CalInfo> DecodeCalInfoReply(std::span<const uint8_t> bytes) {
  if (bytes.size() != kCalInfoReplyBytes) {
    return DataLossError(fmt::format("READCALINFO reply of {} bytes, expected 24", bytes.size()));
  }
  if (GetU16(&bytes[0]) != kRdtHeader) {
    return DataLossError(
        fmt::format("READCALINFO reply header 0x{:04x}, expected 0x1234", GetU16(&bytes[0])));
  }
  CalInfo info;
  info.force_units = bytes[2];
  info.torque_units = bytes[3];
  info.counts_per_force = GetU32(&bytes[4]);
  info.counts_per_torque = GetU32(&bytes[8]);
  for (int i = 0; i < 6; ++i) info.scale_factors[i] = GetU16(&bytes[12 + 2 * i]);
  if (info.counts_per_force == 0 || info.counts_per_torque == 0) {
    return OutOfRangeError(fmt::format("READCALINFO: counts per force {} / per torque {} (zero)",
                                       info.counts_per_force, info.counts_per_torque));
  }
  if (!ati::NetFtForceCodeToNewtons(info.force_units).ok() ||
      !ati::NetFtTorqueCodeToNewtonMetres(info.torque_units).ok()) {
    return OutOfRangeError(fmt::format("READCALINFO: unknown unit codes force {} torque {}",
                                       info.force_units, info.torque_units));
  }
  return info;
}

Result<Scaling> ScalingFromCalInfo(const CalInfo& info) {
  auto f = ati::NetFtForceCodeToNewtons(info.force_units);
  if (!f.ok()) return OutOfRangeError(f.status().message());
  auto t = ati::NetFtTorqueCodeToNewtonMetres(info.torque_units);
  if (!t.ok()) return OutOfRangeError(t.status().message());
  if (info.counts_per_force == 0 || info.counts_per_torque == 0) {
    return OutOfRangeError("READCALINFO: zero counts per unit");
  }
  Scaling s;
  s.counts_per_force = info.counts_per_force;
  s.counts_per_torque = info.counts_per_torque;
  s.newtons_per_force_unit = *f;
  s.newton_metres_per_torque_unit = *t;
  s.force_unit_name = ati::NetFtForceCodeName(info.force_units);
  s.torque_unit_name = ati::NetFtTorqueCodeName(info.torque_units);
  return s;
}

Result<Scaling> ParseNetFtApiXml(std::string_view xml, std::string_view source) {
  auto doc = ati::ParseXml(xml, source);
  if (!doc.ok()) return doc.status();
  const ati::XmlElement& root = *doc;
  auto error = [&](const ati::XmlElement& el, std::string_view what) {
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: <{}>: {}", source, el.line, el.column, el.name, what));
  };
  auto text_of = [&](std::string_view name) -> Result<const ati::XmlElement*> {
    const ati::XmlElement* el = root.Child(name);
    if (el == nullptr) return error(root, fmt::format("no <{}> element", name));
    return el;
  };
  auto number_of = [&](std::string_view name) -> Result<double> {
    auto el = text_of(name);
    if (!el.ok()) return el.status();
    auto v = ati::ParseXmlNumber((*el)->text);
    if (!v.ok()) return error(**el, v.status().message());
    return *v;
  };
  Scaling s;
  auto cpf = number_of("cfgcpf");
  if (!cpf.ok()) return cpf.status();
  auto cpt = number_of("cfgcpt");
  if (!cpt.ok()) return cpt.status();
  if (*cpf <= 0 || *cpt <= 0) {
    return OutOfRangeError(fmt::format("{}: counts per force {} / per torque {} must be positive",
                                       source, *cpf, *cpt));
  }
  s.counts_per_force = *cpf;
  s.counts_per_torque = *cpt;
  auto fu = text_of("scfgfu");
  if (!fu.ok()) return fu.status();
  auto tu = text_of("scfgtu");
  if (!tu.ok()) return tu.status();
  s.force_unit_name = std::string(ati::TrimXmlSpace((*fu)->text));
  s.torque_unit_name = std::string(ati::TrimXmlSpace((*tu)->text));
  auto f = ati::ForceUnitToNewtons(s.force_unit_name);
  if (!f.ok()) return error(**fu, f.status().message());
  auto t = ati::TorqueUnitToNewtonMetres(s.torque_unit_name);
  if (!t.ok()) return error(**tu, t.status().message());
  s.newtons_per_force_unit = *f;
  s.newton_metres_per_torque_unit = *t;
  if (root.Child("comrdtrate") != nullptr) {
    auto rate = number_of("comrdtrate");
    if (!rate.ok()) return rate.status();
    if (*rate < 0 || *rate > 1e6) {
      return error(*root.Child("comrdtrate"), fmt::format("rate {} Hz out of range", *rate));
    }
    s.rdt_rate_hz = static_cast<int>(*rate);
  }
  if (const ati::XmlElement* name = root.Child("cfgnam")) {
    s.configuration_name = std::string(ati::TrimXmlSpace(name->text));
  }
  return s;
}

std::string NetFtApiPath(int configuration) {
  return fmt::format("/netftapi2.xml?index={}", configuration);
}

Result<int> ParseActiveConfiguration(std::string_view xml, std::string_view source) {
  auto doc = ati::ParseXml(xml, source);
  if (!doc.ok()) return doc.status();
  const ati::XmlElement* el = doc->Child("setcfgsel");
  if (el == nullptr) {
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: <{}>: no <setcfgsel> element (the active "
                    "configuration)",
                    source, doc->line, doc->column, doc->name));
  }
  const std::string_view t = ati::TrimXmlSpace(el->text);
  int index = -1;
  auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), index);
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size() || index < 0 ||
      index >= kMaxConfigurations) {
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: <setcfgsel>: '{}' is not a configuration "
                    "index (0..{})",
                    source, el->line, el->column, t, kMaxConfigurations - 1));
  }
  return index;
}

}  // namespace samara::drivers::netft
