#include "test/emulators/power_module/power_module_emulator.h"

#include <chrono>

#include <fmt/format.h>

namespace samara::emulators {
namespace {
constexpr std::chrono::microseconds kWriteTimeout{200'000};
}

Result<std::unique_ptr<PowerModuleEmulator>> PowerModuleEmulator::OpenPty() {
  Result<io::PtyPair> pty = io::PtyPair::Open();
  if (!pty.ok()) return pty.status();
  std::unique_ptr<PowerModuleEmulator> e(new PowerModuleEmulator());
  e->slave_path_ = pty->slave_path();
  e->pty_ = std::move(pty).value();
  return e;
}

Result<std::unique_ptr<PowerModuleEmulator>> PowerModuleEmulator::OpenUdp(uint16_t port) {
  Result<io::UdpSocket> socket = io::UdpSocket::Bind("127.0.0.1", 0);
  if (!socket.ok()) return socket.status();
  std::unique_ptr<PowerModuleEmulator> e(new PowerModuleEmulator());
  e->udp_ = std::move(socket).value();
  e->udp_to_ = io::Endpoint{"127.0.0.1", port};
  return e;
}

Status PowerModuleEmulator::Write(std::string_view bytes) {
  if (pty_) return pty_->master().WriteAll(bytes, kWriteTimeout);
  datagram_.append(bytes);
  if (++lines_in_datagram_ < lines_per_datagram_) return Status::Ok();
  return Flush();
}

Status PowerModuleEmulator::Flush() {
  if (held_) {
    std::string line = std::move(*held_);
    held_.reset();
    ++ledger_.valid;  // nothing newer followed: it arrives in order
    SAMARA_RETURN_IF_ERROR(Write(line));
  }
  if (udp_ && !datagram_.empty()) {
    const auto* data = reinterpret_cast<const uint8_t*>(datagram_.data());
    Status s = udp_->SendTo(std::span<const uint8_t>(data, datagram_.size()), udp_to_);
    datagram_.clear();
    lines_in_datagram_ = 0;
    return s;
  }
  return Status::Ok();
}

Status PowerModuleEmulator::SendBytes(std::string_view bytes) { return Write(bytes); }

power_module::PowerLine PowerModuleEmulator::NextLine() {
  power_module::PowerLine line;
  line.sequence = sequence_++;
  line.module_time_us = module_time_us_;
  module_time_us_ += period_us_;
  return line;
}

Status PowerModuleEmulator::Emit(double voltage_V, double current_A) {
  power_module::PowerLine line = NextLine();
  line.voltage_V = voltage_V;
  line.current_A = current_A;
  return EmitLine(line);
}

Status PowerModuleEmulator::EmitRaw(int64_t voltage_code, int64_t current_code) {
  power_module::PowerLine line = NextLine();
  line.kind = power_module::PowerLine::Kind::kRaw;
  line.voltage_code = voltage_code;
  line.current_code = current_code;
  return EmitLine(line);
}

Status PowerModuleEmulator::EmitLine(const power_module::PowerLine& line) {
  std::string text = power_module::FormatPowerLine(line) + "\r\n";
  if (Chance(rates_.garbage)) {
    std::string junk;
    const int n = std::uniform_int_distribution<int>(1, 40)(rng_);
    for (int i = 0; i < n; ++i) {
      // Printable, never '$' or a line end, so it is exactly one bad line.
      char c = static_cast<char>(std::uniform_int_distribution<int>(0x25, 0x7E)(rng_));
      junk.push_back(c);
    }
    SAMARA_RETURN_IF_ERROR(SendGarbageLine(junk));
  }
  if (Chance(rates_.drop)) {
    ++ledger_.dropped;
    return Status::Ok();
  }
  if (Chance(rates_.bad_checksum)) {
    // Change a digit of the value fields: the checksum no longer matches.
    const size_t at = text.rfind(',') + 1;
    text[at] = text[at] == '9' ? '8' : static_cast<char>(text[at] == '-' ? '7' : text[at] + 1);
    ++ledger_.malformed;
    ++ledger_.dropped;
    return Write(text);
  }
  if (Chance(rates_.partial)) {
    const size_t keep = std::uniform_int_distribution<size_t>(1, text.size() - 4)(rng_);
    ++ledger_.malformed;
    ++ledger_.dropped;
    return Write(text.substr(0, keep) + "\n");
  }
  if (held_) {
    // The held line goes after this newer one: this one is accepted (the
    // held sequence counted as a drop), the held one arrives late.
    std::string older = std::move(*held_);
    held_.reset();
    ++ledger_.valid;
    ++ledger_.dropped;
    ++ledger_.late;
    SAMARA_RETURN_IF_ERROR(Write(text));
    return Write(older);
  }
  if (Chance(rates_.reorder)) {
    held_ = std::move(text);
    return Status::Ok();
  }
  ++ledger_.valid;
  return Write(text);
}

Status PowerModuleEmulator::SkipSequence(uint32_t n) {
  sequence_ += n;
  module_time_us_ += n * period_us_;
  ledger_.dropped += n;
  return Status::Ok();
}

Status PowerModuleEmulator::SendGarbageLine(std::string_view bytes) {
  ++ledger_.malformed;
  return Write(std::string(bytes) + "\n");
}

Status PowerModuleEmulator::SendCrafted(std::string_view tag, std::string_view values) {
  power_module::PowerLine line = NextLine();
  ++ledger_.malformed;
  return Write(power_module::WithChecksum(
                   fmt::format("${},{},{},{}", tag, line.sequence, line.module_time_us, values)) +
               "\r\n");
}

}  // namespace samara::emulators
