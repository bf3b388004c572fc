#include "drivers/io/net/udp_socket.h"

#include <chrono>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace samara::io {
namespace {

using namespace std::chrono_literals;

std::vector<uint8_t> Bytes(std::initializer_list<int> v) {
  std::vector<uint8_t> out;
  for (int b : v) out.push_back(static_cast<uint8_t>(b));
  return out;
}

TEST(ParseHostPortTest, DefaultsAndErrors) {
  auto a = ParseHostPort("192.168.1.1", 49152);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->host, "192.168.1.1");
  EXPECT_EQ(a->port, 49152);
  auto b = ParseHostPort("netft.local:1234", 49152);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->host, "netft.local");
  EXPECT_EQ(b->port, 1234);
  EXPECT_EQ(ParseHostPort("host:", 1).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseHostPort("host:70000", 1).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseHostPort("host:12x", 1).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseHostPort(":80", 1).status().code(), StatusCode::kInvalidArgument);
}

TEST(UdpSocketTest, SendReceiveOnLoopbackWithEphemeralPorts) {
  auto server = UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  ASSERT_NE(server->local_port(), 0);
  auto client = UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(client.ok());
  ASSERT_TRUE(client->Connect("127.0.0.1", server->local_port()).ok());
  const auto msg = Bytes({0x12, 0x34, 0x00, 0x02});
  ASSERT_TRUE(client->Send(msg).ok());

  std::vector<uint8_t> buf(100);
  Endpoint from;
  auto n = server->Receive(buf, 500ms, &from);
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  ASSERT_EQ(*n, 4u);
  EXPECT_EQ(std::vector<uint8_t>(buf.begin(), buf.begin() + 4), msg);
  EXPECT_EQ(from.host, "127.0.0.1");
  EXPECT_EQ(from.port, client->local_port());

  // And back to the sender's endpoint.
  ASSERT_TRUE(server->SendTo(Bytes({7}), from).ok());
  auto m = client->Receive(buf, 500ms);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(*m, 1u);
  EXPECT_EQ(buf[0], 7);
}

TEST(UdpSocketTest, ReceiveTimesOutWithDeadlineExceeded) {
  auto s = UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(s.ok());
  std::vector<uint8_t> buf(16);
  const auto t0 = std::chrono::steady_clock::now();
  auto n = s->Receive(buf, 30ms);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(n.status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_GE(waited, 29ms);
  EXPECT_LT(waited, 1s);
}

TEST(UdpSocketTest, TruncatedDatagramReportsItsTrueLength) {
  auto server = UdpSocket::Bind("127.0.0.1", 0);
  auto client = UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(server.ok() && client.ok());
  ASSERT_TRUE(client->SendTo(std::vector<uint8_t>(40, 1), {"127.0.0.1", server->local_port()}).ok());
  std::vector<uint8_t> buf(36);
  auto n = server->Receive(buf, 500ms);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 40u);
}

TEST(UdpSocketTest, DrainPendingReadsEverythingQueuedWithoutWaiting) {
  auto server = UdpSocket::Bind("127.0.0.1", 0);
  auto client = UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(server.ok() && client.ok());
  ASSERT_TRUE(client->Connect("127.0.0.1", server->local_port()).ok());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(client->Send(Bytes({i, i + 1})).ok());
  // Wait for the first so all 50 are surely queued on loopback.
  std::vector<uint8_t> first(8);
  ASSERT_TRUE(server->Receive(first, 500ms).ok());
  std::vector<std::vector<uint8_t>> got;
  auto n = server->DrainPending(&got);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, 49u);
  ASSERT_EQ(got.size(), 49u);
  EXPECT_EQ(got.back(), Bytes({49, 50}));
  // Nothing left: returns zero immediately.
  const auto t0 = std::chrono::steady_clock::now();
  auto none = server->DrainPending(&got);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(*none, 0u);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 100ms);
}

TEST(UdpSocketTest, ReceiveBufferSizeIsGranted) {
  auto s = UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->SetReceiveBufferSize(64 * 1024).ok());
  auto size = s->ReceiveBufferSize();
  ASSERT_TRUE(size.ok());
  EXPECT_GE(*size, 64 * 1024);  // Linux doubles the request
  EXPECT_EQ(s->SetReceiveBufferSize(0).code(), StatusCode::kInvalidArgument);
}

TEST(UdpSocketTest, ConnectedPeerThatIsGoneIsUnavailable) {
  // A port that was bound and closed: the ICMP unreachable reaches a
  // connected socket as ECONNREFUSED.
  uint16_t dead_port;
  {
    auto tmp = UdpSocket::Bind("127.0.0.1", 0);
    ASSERT_TRUE(tmp.ok());
    dead_port = tmp->local_port();
  }
  auto s = UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->Connect("127.0.0.1", dead_port).ok());
  ASSERT_TRUE(s->Send(Bytes({1})).ok());
  std::vector<uint8_t> buf(8);
  auto n = s->Receive(buf, 500ms);
  EXPECT_EQ(n.status().code(), StatusCode::kUnavailable) << n.status().ToString();
}

TEST(UdpSocketTest, BadHostIsInvalidArgument) {
  EXPECT_EQ(UdpSocket::Bind("no such host.invalid", 0).status().code(),
            StatusCode::kInvalidArgument);
  UdpSocket closed;
  std::vector<uint8_t> buf(8);
  EXPECT_EQ(closed.Receive(buf, 1ms).status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace samara::io
