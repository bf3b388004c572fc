// Net F/T decoders on arbitrary bytes: the first byte picks the decoder
// (RDT datagram + sequence tracking, READCALINFO reply, netftapi2.xml).
// Accepted scalings turn every count into a finite force and torque.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "drivers/ati/netft/protocol.h"

using namespace samara::drivers::netft;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t selector = data[0] % 3;
  std::span<const uint8_t> rest(data + 1, size - 1);
  switch (selector) {
    case 0: {
      std::vector<RdtRecord> records;
      if (DecodeRdtRecords(rest, &records).ok()) {
        if (records.size() * kRdtRecordBytes != rest.size()) __builtin_trap();
        SequenceTracker t;
        for (const auto& r : records) {
          t.Observe(r.rdt_sequence);
          (void)DescribeStatus(r.status);
          (void)ClassifyStatus(r.status);
          // Round trip: re-encoding gives the same bytes.
          const auto bytes = EncodeRdtRecord(r);
          std::vector<RdtRecord> again;
          if (!DecodeRdtRecords(bytes, &again).ok() || again.size() != 1 ||
              again[0].counts != r.counts || again[0].rdt_sequence != r.rdt_sequence) {
            __builtin_trap();
          }
        }
      } else if (!records.empty()) {
        __builtin_trap();  // a rejected datagram must append nothing
      }
      (void)DecodeRdtRequest(rest);
      break;
    }
    case 1: {
      auto info = DecodeCalInfoReply(rest);
      if (info.ok()) {
        auto s = ScalingFromCalInfo(*info);
        if (!s.ok()) __builtin_trap();
        // Any count the box can send converts to a finite force and torque.
        for (int32_t c : {INT32_MIN, INT32_MAX, 1, -1}) {
          if (!std::isfinite(s->ForceN(c)) || !std::isfinite(s->TorqueNm(c))) __builtin_trap();
        }
      }
      break;
    }
    default: {
      auto s = ParseNetFtApiXml(
          std::string_view(reinterpret_cast<const char*>(rest.data()), rest.size()), "fuzz.xml");
      if (s.ok()) {
        if (!(s->counts_per_force > 0 && s->counts_per_torque > 0)) __builtin_trap();
        for (int32_t c : {INT32_MIN, INT32_MAX, 1, -1}) {
          if (!std::isfinite(s->ForceN(c)) || !std::isfinite(s->TorqueNm(c))) __builtin_trap();
        }
      }
      break;
    }
  }
  return 0;
}
