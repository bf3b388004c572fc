// LCM writes every field and every event-log header big-endian. One load and
// a byte swap on the little-endian hosts the bench runs on; memcpy because
// the fields of a log or a datagram sit at any alignment.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

namespace samara::logio {

inline uint32_t LoadBigU32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap32(v);
  return v;
}
inline uint64_t LoadBigU64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap64(v);
  return v;
}
inline int32_t LoadBigI32(const uint8_t* p) { return static_cast<int32_t>(LoadBigU32(p)); }
inline int64_t LoadBigI64(const uint8_t* p) { return static_cast<int64_t>(LoadBigU64(p)); }
inline double LoadBigF64(const uint8_t* p) { return std::bit_cast<double>(LoadBigU64(p)); }

inline void StoreBigU32(uint8_t* p, uint32_t v) {
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap32(v);
  std::memcpy(p, &v, sizeof v);
}
inline void StoreBigI64(uint8_t* p, int64_t s) {
  uint64_t v = static_cast<uint64_t>(s);
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap64(v);
  std::memcpy(p, &v, sizeof v);
}

}  // namespace samara::logio
