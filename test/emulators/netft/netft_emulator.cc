#include "test/emulators/netft/netft_emulator.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "drivers/ati/common/units.h"

namespace samara::emulators {

using drivers::netft::RdtCommand;
using drivers::netft::RdtRecord;
using namespace std::chrono_literals;

namespace {

// "a is after b" on the wrapping 32-bit sequence.
bool SeqAtOrAfter(uint32_t a, uint32_t b) { return static_cast<int32_t>(a - b) >= 0; }

}  // namespace

Result<std::unique_ptr<NetFtEmulator>> NetFtEmulator::Start(NetFtEmulatorOptions options) {
  if (options.rate_hz <= 0 || options.records_per_datagram <= 0 ||
      options.calinfo.counts_per_force == 0 || options.calinfo.counts_per_torque == 0) {
    return InvalidArgumentError("netft emulator: rate, records per datagram and counts must be positive");
  }
  if (!options.configurations.empty()) {
    if (options.active_configuration < 0 ||
        options.active_configuration >= static_cast<int>(options.configurations.size())) {
      return InvalidArgumentError("netft emulator: active configuration out of range");
    }
    options.calinfo = options.configurations[options.active_configuration];
  }
  std::unique_ptr<NetFtEmulator> e(new NetFtEmulator(std::move(options)));
  auto udp = io::UdpSocket::Bind("127.0.0.1", 0);
  if (!udp.ok()) return udp.status();
  e->udp_ = std::move(*udp);
  auto tcp = io::TcpListener::Listen("127.0.0.1", 0);
  if (!tcp.ok()) return tcp.status();
  e->tcp_ = std::move(*tcp);
  auto http = io::TcpListener::Listen("127.0.0.1", 0);
  if (!http.ok()) return http.status();
  e->http_ = std::move(*http);
  e->http_port_ = e->http_.local_port();
  // Off: the port was taken and let go, so it is known and nothing answers.
  if (e->options_.http_off) e->http_ = io::TcpListener();
  e->next_sequence_ = e->options_.first_sequence;
  e->udp_thread_ = std::thread([p = e.get()] { p->UdpLoop(); });
  e->tcp_thread_ = std::thread([p = e.get()] { p->TcpLoop(); });
  if (!e->options_.http_off) e->http_thread_ = std::thread([p = e.get()] { p->HttpLoop(); });
  return e;
}

NetFtEmulator::~NetFtEmulator() {
  quit_ = true;
  if (udp_thread_.joinable()) udp_thread_.join();
  if (tcp_thread_.joinable()) tcp_thread_.join();
  if (http_thread_.joinable()) http_thread_.join();
}

std::string NetFtEmulator::rdt_uri() const { return fmt::format("netft://127.0.0.1:{}", rdt_port()); }

void NetFtEmulator::SetWrench(const std::array<double, 6>& wrench) {
  std::lock_guard lock(mu_);
  options_.wrench = wrench;
}

void NetFtEmulator::SetFaults(const NetFtFaults& faults) {
  std::lock_guard lock(mu_);
  options_.faults = faults;
}

std::array<int32_t, 6> NetFtEmulator::CountsFor(const std::array<double, 6>& wrench) const {
  std::array<int32_t, 6> out{};
  for (int i = 0; i < 6; ++i) {
    const double cp = i < 3 ? options_.calinfo.counts_per_force : options_.calinfo.counts_per_torque;
    double c = std::round(wrench[i] * cp);
    c = std::clamp(c, static_cast<double>(std::numeric_limits<int32_t>::min()),
                   static_cast<double>(std::numeric_limits<int32_t>::max()));
    out[i] = static_cast<int32_t>(c);
  }
  return out;
}

std::string NetFtEmulator::Xml(int index) const {
  std::lock_guard lock(mu_);
  if (options_.faults.xml_override) return *options_.faults.xml_override;
  const bool several = !options_.configurations.empty();
  if (several && (index < 0 || index >= static_cast<int>(options_.configurations.size())))
    index = 0;
  const drivers::netft::CalInfo& c = several ? options_.configurations[index] : options_.calinfo;
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<netft>\n"
      "<prodname>Net F/T emulator &amp; friends</prodname>\n"
      "<setcfgsel>{}</setcfgsel>\n<cfgnam>config {}</cfgnam>\n"
      "<cfgcalsn>FT00000</cfgcalsn>\n"
      "<scfgfu>{}</scfgfu><scfgtu>{}</scfgtu>\n"
      "<cfgcpf>{}</cfgcpf><cfgcpt>{}</cfgcpt>\n"
      "<comrdtrate>{}</comrdtrate>\n</netft>\n",
      options_.active_configuration, index, drivers::ati::NetFtForceCodeName(c.force_units),
      drivers::ati::NetFtTorqueCodeName(c.torque_units), c.counts_per_force, c.counts_per_torque,
      options_.rate_hz);
}

bool NetFtEmulator::WaitForCommands(RdtCommand command, int count,
                                    std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  return cv_.wait_for(lock, timeout, [&] {
    return commands_[static_cast<uint16_t>(command) & 0xFF] >= count;
  });
}

int NetFtEmulator::command_count(RdtCommand command) const {
  std::lock_guard lock(mu_);
  return commands_[static_cast<uint16_t>(command) & 0xFF];
}

uint32_t NetFtEmulator::last_sample_count() const {
  std::lock_guard lock(mu_);
  return last_sample_count_;
}

void NetFtEmulator::HandleRequest(std::span<const uint8_t> bytes, const io::Endpoint& from) {
  auto req = drivers::netft::DecodeRdtRequest(bytes);
  std::lock_guard lock(mu_);
  if (!req.ok()) {
    ++malformed_requests_;
    return;
  }
  commands_[static_cast<uint16_t>(req->command) & 0xFF]++;
  last_sample_count_ = req->sample_count;
  switch (req->command) {
    case RdtCommand::kStartRealtime:
    case RdtCommand::kStartBuffered:
      if (options_.faults.lose_start_commands > 0) {
        --options_.faults.lose_start_commands;
        --commands_[static_cast<uint16_t>(req->command) & 0xFF];  // it never arrived
        ++lost_starts_;
        break;
      }
      if (options_.faults.sticky_client && have_sticky_client_ &&
          (from.host != client_.host || from.port != client_.port)) {
        break;  // a box in the field ignores a client on another port
      }
      // One client at a time: a new start takes the stream.
      client_ = from;
      have_sticky_client_ = true;
      streaming_ = true;
      buffered_ = req->command == RdtCommand::kStartBuffered;
      remaining_ = req->sample_count;
      next_send_ = std::chrono::steady_clock::now();
      break;
    case RdtCommand::kStop:
      streaming_ = false;
      break;
    case RdtCommand::kSetSoftwareBias:
      bias_counts_ = CountsFor(options_.wrench);
      break;
    default:
      break;
  }
  cv_.notify_all();
}

void NetFtEmulator::SendDue() {
  using Datagram = std::vector<uint8_t>;
  std::vector<Datagram> datagrams;
  io::Endpoint to;
  {
    std::lock_guard lock(mu_);
    if (!streaming_) return;
    const auto now = std::chrono::steady_clock::now();
    const int per = buffered_ ? options_.records_per_datagram : 1;
    const auto period = std::chrono::nanoseconds(1000000000LL * per / options_.rate_hz);
    if (now - next_send_ > 100ms) next_send_ = now;  // do not burst after a stall
    const NetFtFaults& f = options_.faults;
    while (streaming_ && next_send_ <= now && datagrams.size() < 64) {
      next_send_ += period;
      std::vector<std::array<uint8_t, drivers::netft::kRdtRecordBytes>> records;
      std::vector<size_t> garbage_positions;
      for (int i = 0; i < per; ++i) {
        const uint32_t seq = next_sequence_;
        if (f.silent_after && !SeqAtOrAfter(*f.silent_after, seq)) break;
        ++next_sequence_;
        ++ft_sequence_;
        if (remaining_ > 0 && --remaining_ == 0) streaming_ = false;
        if (f.drop.count(seq)) continue;
        RdtRecord r;
        r.rdt_sequence = seq;
        r.ft_sequence = ft_sequence_;
        r.status = f.status_from != 0 && SeqAtOrAfter(seq, f.status_from) ? f.status : 0;
        if (f.override_from && SeqAtOrAfter(seq, *f.override_from)) {
          r.counts = f.override_counts;
        } else {
          const auto raw = CountsFor(options_.wrench);
          for (int k = 0; k < 6; ++k) r.counts[k] = raw[k] - bias_counts_[k];
        }
        const auto bytes = drivers::netft::EncodeRdtRecord(r);
        if (f.swap_next.count(seq)) {
          held_ = bytes;
        } else {
          records.push_back(bytes);
          if (f.duplicate.count(seq)) records.push_back(bytes);
          if (held_) {
            records.push_back(*held_);
            held_.reset();
          }
        }
        if (f.garbage_after.count(seq)) garbage_positions.push_back(records.size());
        if (!streaming_) break;
      }
      // Real-time: one record per datagram; buffered: all in one.
      size_t g = 0;
      Datagram current;
      for (size_t i = 0; i < records.size(); ++i) {
        current.insert(current.end(), records[i].begin(), records[i].end());
        if (!buffered_) {
          datagrams.push_back(std::move(current));
          current.clear();
        }
        while (!buffered_ && g < garbage_positions.size() && garbage_positions[g] == i + 1) {
          datagrams.emplace_back(f.garbage_bytes, 0xA5);
          ++g;
        }
      }
      if (!current.empty()) datagrams.push_back(std::move(current));
      for (; g < garbage_positions.size(); ++g) datagrams.emplace_back(f.garbage_bytes, 0xA5);
    }
    to = client_;
  }
  for (const auto& d : datagrams) {
    if (udp_.SendTo(d, to).ok() && d.size() % drivers::netft::kRdtRecordBytes == 0) {
      records_sent_ += d.size() / drivers::netft::kRdtRecordBytes;
    }
  }
}

void NetFtEmulator::UdpLoop() {
  std::vector<uint8_t> buf(2048);
  while (!quit_) {
    std::chrono::microseconds wait = 5ms;
    {
      std::lock_guard lock(mu_);
      if (streaming_) {
        auto until = std::chrono::duration_cast<std::chrono::microseconds>(
            next_send_ - std::chrono::steady_clock::now());
        wait = std::clamp(until, std::chrono::microseconds(0), std::chrono::microseconds(5ms));
      }
    }
    io::Endpoint from;
    auto n = udp_.Receive(buf, wait, &from);
    if (n.ok()) {
      HandleRequest(std::span<const uint8_t>(buf.data(), std::min(*n, buf.size())), from);
    }
    SendDue();
  }
}

void NetFtEmulator::TcpLoop() {
  while (!quit_) {
    auto conn = tcp_.Accept(20ms);
    if (!conn.ok()) continue;
    std::array<uint8_t, drivers::netft::kCalInfoRequestBytes> req{};
    if (!conn->ReadExact(req, 1s).ok()) continue;
    if (!drivers::netft::CheckCalInfoRequest(req).ok()) {
      ++malformed_requests_;
      continue;
    }
    size_t truncate;
    std::array<uint8_t, drivers::netft::kCalInfoReplyBytes> reply;
    {
      std::lock_guard lock(mu_);
      reply = drivers::netft::EncodeCalInfoReply(options_.calinfo);
      truncate = options_.faults.truncate_calinfo;
    }
    const size_t len = truncate > 0 ? std::min(truncate, reply.size()) : reply.size();
    (void)conn->WriteAll(std::span<const uint8_t>(reply.data(), len), 1s);
  }
}

void NetFtEmulator::HttpLoop() {
  while (!quit_) {
    auto conn = http_.Accept(20ms);
    if (!conn.ok()) continue;
    std::string request;
    uint8_t buf[1024];
    while (request.find("\r\n\r\n") == std::string::npos && request.size() < 8192) {
      auto n = conn->ReadSome(buf, 1s);
      if (!n.ok()) break;
      request.append(reinterpret_cast<char*>(buf), *n);
    }
    bool not_found;
    {
      std::lock_guard lock(mu_);
      not_found = options_.faults.http_404;
    }
    std::string reply;
    int index = 0;
    bool page = request.rfind("GET /netftapi2.xml ", 0) == 0;
    if (!page && request.rfind("GET /netftapi2.xml?index=", 0) == 0) {
      const char* first = request.data() + 25;
      auto [end, ec] = std::from_chars(first, request.data() + request.size(), index);
      page = ec == std::errc() && *end == ' ';
    }
    if (not_found || !page) {
      reply = "HTTP/1.0 404 Not Found\r\nContent-Length: 0\r\n\r\n";
    } else {
      const std::string body = Xml(index);
      reply = fmt::format("HTTP/1.0 200 OK\r\nContent-Type: text/xml\r\nContent-Length: {}\r\n\r\n{}",
                          body.size(), body);
    }
    (void)conn->WriteAll(reply, 1s);
  }
}

}  // namespace samara::emulators
