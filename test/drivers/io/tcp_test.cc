#include "drivers/io/net/tcp.h"

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace samara::io {
namespace {

using namespace std::chrono_literals;

TEST(TcpTest, ConnectWriteReadOnLoopback) {
  auto listener = TcpListener::Listen("127.0.0.1", 0);
  ASSERT_TRUE(listener.ok()) << listener.status().ToString();
  std::thread server([&] {
    auto conn = listener->Accept(2s);
    ASSERT_TRUE(conn.ok());
    uint8_t req[5];
    ASSERT_TRUE(conn->ReadExact(req, 2s).ok());
    ASSERT_TRUE(conn->WriteAll(std::string_view(reinterpret_cast<char*>(req), 5), 2s).ok());
  });
  auto client = TcpConnection::Connect("127.0.0.1", listener->local_port(), 1s);
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  ASSERT_TRUE(client->WriteAll(std::string_view("hello"), 1s).ok());
  uint8_t reply[5];
  ASSERT_TRUE(client->ReadExact(reply, 2s).ok());
  EXPECT_EQ(std::string(reinterpret_cast<char*>(reply), 5), "hello");
  server.join();
  // The server closed: the next read says so.
  uint8_t more[1];
  EXPECT_EQ(client->ReadSome(more, 1s).status().code(), StatusCode::kUnavailable);
}

TEST(TcpTest, RefusedConnectionIsUnavailable) {
  uint16_t port;
  {
    auto l = TcpListener::Listen("127.0.0.1", 0);
    ASSERT_TRUE(l.ok());
    port = l->local_port();
  }
  auto c = TcpConnection::Connect("127.0.0.1", port, 1s);
  EXPECT_EQ(c.status().code(), StatusCode::kUnavailable);
}

TEST(TcpTest, SilentPeerGivesDeadlineExceeded) {
  auto listener = TcpListener::Listen("127.0.0.1", 0);
  ASSERT_TRUE(listener.ok());
  auto client = TcpConnection::Connect("127.0.0.1", listener->local_port(), 1s);
  ASSERT_TRUE(client.ok());
  auto conn = listener->Accept(1s);  // accepted, never answers
  ASSERT_TRUE(conn.ok());
  ASSERT_TRUE(conn->WriteAll(std::string_view("ab"), 1s).ok());
  uint8_t buf[4];
  Status s = client->ReadExact(buf, 50ms);
  EXPECT_EQ(s.code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(s.message().find("got 2 of 4"), std::string::npos) << s.message();
  EXPECT_EQ(listener->Accept(10ms).status().code(), StatusCode::kDeadlineExceeded);
}

// A peer that never stops sending (an HTTP reply that never ends) cannot
// hold ReadToEnd past its timeout, however much it sends and however large
// the size cap.
TEST(TcpTest, AReplyThatNeverEndsIsCutAtTheDeadline) {
  auto listener = TcpListener::Listen("127.0.0.1", 0);
  ASSERT_TRUE(listener.ok()) << listener.status().ToString();
  std::atomic<bool> stop{false};
  std::thread server([&] {
    auto conn = listener->Accept(5s);
    if (!conn.ok()) return;
    const std::string chunk(512, 'x');
    const auto cap = std::chrono::steady_clock::now() + 30s;
    while (!stop && std::chrono::steady_clock::now() < cap) {
      if (!conn->WriteAll(chunk, 1s).ok()) break;
    }
  });
  auto client = TcpConnection::Connect("127.0.0.1", listener->local_port(), 2s);
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  const auto t0 = std::chrono::steady_clock::now();
  auto reply = client->ReadToEnd(200ms, size_t{1} << 30);
  const auto took = std::chrono::steady_clock::now() - t0;
  stop = true;
  client->Close();
  server.join();
  ASSERT_FALSE(reply.ok());
  EXPECT_EQ(reply.status().code(), StatusCode::kDeadlineExceeded) << reply.status().ToString();
  EXPECT_LT(took, 5s);
}

TEST(TcpTest, HttpGetReturnsBodyAndMapsStatuses) {
  auto listener = TcpListener::Listen("127.0.0.1", 0);
  ASSERT_TRUE(listener.ok());
  std::thread server([&] {
    for (const char* reply : {"HTTP/1.1 200 OK\r\nContent-Type: text/xml\r\n\r\n<a>1</a>",
                              "HTTP/1.0 404 Not Found\r\n\r\n", "garbage"}) {
      auto conn = listener->Accept(2s);
      ASSERT_TRUE(conn.ok());
      uint8_t buf[512];
      std::string req;
      while (req.find("\r\n\r\n") == std::string::npos) {
        auto n = conn->ReadSome(buf, 2s);
        ASSERT_TRUE(n.ok());
        req.append(reinterpret_cast<char*>(buf), *n);
      }
      EXPECT_EQ(req.rfind("GET /netftapi2.xml HTTP/1.0\r\n", 0), 0u) << req;
      ASSERT_TRUE(conn->WriteAll(std::string_view(reply), 2s).ok());
    }
  });
  const uint16_t port = listener->local_port();
  auto ok = HttpGet("127.0.0.1", port, "/netftapi2.xml", 2s);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(*ok, "<a>1</a>");
  EXPECT_EQ(HttpGet("127.0.0.1", port, "/netftapi2.xml", 2s).status().code(),
            StatusCode::kNotFound);
  EXPECT_EQ(HttpGet("127.0.0.1", port, "/netftapi2.xml", 2s).status().code(),
            StatusCode::kDataLoss);
  server.join();
}

}  // namespace
}  // namespace samara::io
