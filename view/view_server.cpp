// ffrig-view's HTTP side (view_server.hpp).
#include "view_server.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <sodium.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <fstream>
#include <sstream>

#include "ffrig/errors.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::view {
namespace {

constexpr std::size_t kMaxFileBytes = 4 << 20;  // uPlot's minified file is ~50 kB

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ConfigError(
        fmt::format("ffrig-view: cannot read {} (run scripts/setup.sh: "
                    "it installs the page's files)",
                    path));
  std::string bytes(kMaxFileBytes + 1, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (bytes.size() > kMaxFileBytes)
    throw ConfigError(fmt::format("ffrig-view: {} is over {} bytes", path, kMaxFileBytes));
  return bytes;
}

/// Constant time, so that the answer's timing says nothing about how much of a guess was right.
bool same_token(const std::string& given, const std::string& token) {
  return given.size() == token.size() && !token.empty() &&
         sodium_memcmp(given.data(), token.data(), token.size()) == 0;
}

}  // namespace

std::string new_token() {
  if (sodium_init() < 0) throw Error("libsodium cannot be initialised");
  std::array<unsigned char, 16> bytes;
  randombytes_buf(bytes.data(), bytes.size());
  std::array<char, 33> hex;
  sodium_bin2hex(hex.data(), hex.size(), bytes.data(), bytes.size());
  return std::string(hex.data(), 32);
}

ViewServer::ViewServer(SnapshotSlot& slot, ServerOptions options)
    : slot_(slot), options_(std::move(options)), server_(std::make_unique<httplib::Server>()) {
  if (options_.token.empty()) options_.token = new_token();
  const std::pair<const char*, const char*> files[] = {
      {"index.html", "text/html; charset=utf-8"},
      {"app.js", "text/javascript; charset=utf-8"},
      {"style.css", "text/css; charset=utf-8"},
      {"uPlot.iife.min.js", "text/javascript; charset=utf-8"},
      {"uPlot.min.css", "text/css; charset=utf-8"}};
  for (const auto& [name, type] : files)
    files_[name] = {type, read_file(options_.web_dir + "/" + name)};
  // The page asks for its files and its stream with the token it was opened with.
  std::string& page = files_["index.html"].second;
  for (std::size_t at; (at = page.find("__TOKEN__")) != std::string::npos;)
    page.replace(at, 9, options_.token);
  routes();
}

ViewServer::~ViewServer() { stop(); }

void ViewServer::routes() {
  httplib::Server& s = *server_;
  s.set_write_timeout(5, 0);  // a browser that reads nothing for 5 s is dropped
  // A thread per connection: a browser keeps several open (keep-alive) and one waiting for the
  // next state, and the streams hold theirs. httplib's default pool (8) would make a new request
  // wait for a kept-alive one to time out (seconds); idle connections are let go after 2 s.
  const int threads = 16 + options_.max_streams;
  s.new_task_queue = [threads] {
    return new httplib::ThreadPool(static_cast<std::size_t>(threads));
  };
  s.set_keep_alive_timeout(2);
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (same_token(req.get_param_value("token"), options_.token))
      return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content("ffrig-view: no token, no data: open the URL ffrig-view printed at start\n",
                    "text/plain; charset=utf-8");
    return httplib::Server::HandlerResponse::Handled;
  });
  s.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    const auto& [type, bytes] = files_.at("index.html");
    res.set_header("Cache-Control", "no-store");
    res.set_content(bytes, type.c_str());
  });
  s.Get(R"(/static/([A-Za-z.]+))", [this](const httplib::Request& req, httplib::Response& res) {
    const auto it = files_.find(req.matches[1].str());
    if (it == files_.end() || it->first == "index.html") {
      res.status = 404;
      return;
    }
    res.set_content(it->second.second, it->second.first.c_str());
  });
  // The page's updates: ?after=V answers once a version newer than V exists (or after 10 s,
  // the newest as it is). The page asks for the next state only when it has drawn the last one:
  // one state in flight per browser, so a slow browser never works through a backlog.
  s.Get("/state.json", [this](const httplib::Request& req, httplib::Response& res) {
    std::uint64_t version = 0;
    SnapshotSlot::Snapshot snap;
    if (req.has_param("after")) {
      try {
        version = std::stoull(req.get_param_value("after"));
      } catch (const std::exception&) {
        version = 0;
      }
      snap = slot_.wait_newer(version, std::chrono::milliseconds(10'000));
    }
    if (!snap) snap = slot_.latest(version);
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Ffrig-Version", std::to_string(version));
    // Not "application/json" exactly: httplib would brotli-compress ~100 kB 4 times a second for
    // every browser (Chromium asks for br), ~0.7 s each on a busy machine, for loopback.
    res.set_content(snap ? *snap : std::string("{}"), "application/json; charset=utf-8");
  });
  s.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    if (streams_.fetch_add(1) >= options_.max_streams) {
      streams_.fetch_sub(1);
      res.status = 503;
      res.set_content(fmt::format("ffrig-view: {} browsers follow already\n", options_.max_streams),
                      "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-store");
    auto seen = std::make_shared<std::uint64_t>(0);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, seen](std::size_t, httplib::DataSink& sink) {
          // The newest version when this browser is ready for one: versions it was too slow
          // for are skipped, never queued.
          const SnapshotSlot::Snapshot snap =
              slot_.wait_newer(*seen, std::chrono::milliseconds(1000));
          if (slot_.closed()) {
            sink.done();
            return true;
          }
          const std::string msg = snap ? "data: " + *snap + "\n\n" : std::string(": idle\n\n");
          return sink.write(msg.data(), msg.size());
        },
        [this](bool) { streams_.fetch_sub(1); });
  });
}

void ViewServer::start() {
  httplib::Server& s = *server_;
  bool bound = false;
  if (!options_.unix_path.empty()) {
    s.set_address_family(AF_UNIX);
    ::unlink(options_.unix_path.c_str());  // a socket a previous run left
    bound = s.bind_to_port(options_.unix_path, 80);
    // Only this user may connect (the relay runs as this user): the socket, not the token, is
    // the first gate.
    if (bound) ::chmod(options_.unix_path.c_str(), 0600);
    port_ = 0;
  } else if (options_.port == 0) {
    port_ = s.bind_to_any_port(options_.host);
    bound = port_ > 0;
  } else {
    bound = s.bind_to_port(options_.host, options_.port);
    port_ = options_.port;
  }
  if (!bound)
    throw ConfigError(fmt::format("ffrig-view: cannot listen on {}",
                                  options_.unix_path.empty()
                                      ? fmt::format("{}:{}", options_.host, options_.port)
                                      : options_.unix_path));
  // The server's worker threads are the listener's children and inherit its mask.
  thread_ = rig::start_thread_without_shutdown_signals([&s] { s.listen_after_bind(); });
}

void ViewServer::stop() {
  slot_.close();
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string ViewServer::url() const {
  if (!options_.unix_path.empty())
    return fmt::format("unix:{} ?token={}", options_.unix_path, options_.token);
  const bool v6 = options_.host.find(':') != std::string::npos;
  return fmt::format("http://{}{}{}:{}/?token={}", v6 ? "[" : "", options_.host, v6 ? "]" : "",
                     port_, options_.token);
}

}  // namespace ffrig::view
