// ffrig-view's server on 127.0.0.1 (loopback only), fed by a SnapshotSlot as the bus side
// feeds it: no token (or another one), 403 and no data; the token opens the page, its files and
// the state; a browser that stops reading never holds the bus side up, and it keeps at most the
// snapshot it was writing (the versions it missed are freed, not queued).
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "snapshot_slot.hpp"
#include "view_server.hpp"

namespace ffrig::view {
namespace {

/// A web folder with stand-ins for the page's files.
std::string web_dir() {
  char tmpl[] = "/tmp/ffrig-view-test-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  for (const char* name :
       {"index.html", "app.js", "style.css", "uPlot.iife.min.js", "uPlot.min.css"}) {
    std::ofstream(dir + "/" + name)
        << (std::string(name) == "index.html" ? "<script src=\"static/app.js?token=__TOKEN__\">"
                                              : name);
  }
  return dir;
}

class ViewServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions o;
    o.web_dir = web_dir();
    o.token = "0123456789abcdef0123456789abcdef";
    server_ = std::make_unique<ViewServer>(slot_, o);
    server_->start();
    slot_.publish(R"({"tasks":[{"task":0,"theta_text":"[16, 1e-05]"}]})");
  }
  void TearDown() override { server_->stop(); }
  httplib::Result get(const std::string& path) {
    httplib::Client c("127.0.0.1", server_->port());
    return c.Get(path.c_str());
  }
  SnapshotSlot slot_;
  std::unique_ptr<ViewServer> server_;
  const std::string token_ = "0123456789abcdef0123456789abcdef";
};

TEST_F(ViewServerTest, NoTokenNoData) {
  for (const std::string path :
       {"/", "/state.json", "/events", "/static/app.js", "/state.json?token=",
        "/state.json?token=0123456789abcdef0123456789abcdee",  // one digit off
        "/state.json?token=0123456789abcdef"}) {               // a prefix
    const auto r = get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 403) << path;
    EXPECT_EQ(r->body.find("theta"), std::string::npos) << path;
  }
}

TEST_F(ViewServerTest, TheTokenOpensThePageItsFilesAndTheState) {
  auto r = get("/?token=" + token_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("app.js?token=" + token_), std::string::npos) << r->body;
  r = get("/static/uPlot.iife.min.js?token=" + token_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, "uPlot.iife.min.js");
  r = get("/state.json?token=" + token_);
  ASSERT_TRUE(r);
  EXPECT_NE(r->body.find("[16, 1e-05]"), std::string::npos);
  EXPECT_EQ(server_->url(),
            "http://127.0.0.1:" + std::to_string(server_->port()) + "/?token=" + token_);
}

TEST_F(ViewServerTest, AStalledBrowserNeitherBlocksTheBusSideNorQueuesSnapshots) {
  // A browser that asks for the stream and then reads nothing: its socket buffers fill up.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  const int small = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(server_->port()));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string req = "GET /events?token=" + token_ + " HTTP/1.1\r\nHost: x\r\n\r\n";
  ASSERT_EQ(::write(fd, req.data(), req.size()), static_cast<ssize_t>(req.size()));
  // The bus side publishes 200 snapshots of 1 MB: each returns at once (no reader is waited
  // for); of all of them only what a reader holds stays alive.
  std::weak_ptr<const std::string> early;
  for (int i = 0; i < 200; ++i) {
    slot_.publish(std::string(1 << 20, static_cast<char>('a' + i % 26)));
    if (i == 10) early = slot_.latest();
  }
  EXPECT_EQ(slot_.version(), 201u);
  // Version 11 is neither the newest nor (the stalled browser took an earlier one or the
  // newest) still held by a stream: freed.
  for (int i = 0; i < 800 && !early.expired(); ++i) ::usleep(10'000);  // write timeout 5 s
  EXPECT_TRUE(early.expired());
  // Another browser still gets the newest state.
  const auto r = get("/state.json?token=" + token_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body.size(), std::size_t{1} << 20);
  ::close(fd);
}

}  // namespace
}  // namespace ffrig::view
