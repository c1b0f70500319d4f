// ffrig-view's HTTP side (cpp-httplib): the page and its files from disk (the web folder, read
// once at start), the page state as JSON (long-polled by the page: ?after=VERSION), and the same
// states as server-sent events (/events) for other clients. Every
// request must carry the token (?token=...): without it, or with another, 403 and no data. The
// server reads only from the SnapshotSlot: no request ever reaches the bus side.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "snapshot_slot.hpp"

namespace httplib {
class Server;
}

namespace ffrig::view {

struct ServerOptions {
  std::string host = "127.0.0.1";  ///< --listen's address
  int port = 0;                    ///< 0: any free port
  std::string unix_path;           ///< listen on this Unix socket instead (the launcher's relay)
  std::string web_dir;             ///< index.html, app.js, style.css, uPlot's files
  std::string token;               ///< "" : a new random one (new_token())
  int max_streams = 8;             ///< browsers following at once (more: 503)
};

/// 32 hex digits from libsodium's random generator.
std::string new_token();

class ViewServer {
 public:
  /// Reads the web folder's files. @throws ffrig::ConfigError naming a file that is missing.
  ViewServer(SnapshotSlot& slot, ServerOptions options);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  /// Binds and serves on a thread of its own. @throws ffrig::ConfigError if it cannot bind.
  void start();
  /// Ends every stream and the server.
  void stop();
  int port() const { return port_; }
  const std::string& token() const { return options_.token; }
  /// http://HOST:PORT/?token=TOKEN (for a Unix socket: the path and the token).
  std::string url() const;
  int streams() const { return streams_.load(); }

 private:
  void routes();
  SnapshotSlot& slot_;
  ServerOptions options_;
  std::map<std::string, std::pair<std::string, std::string>> files_;  // name -> (type, bytes)
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  std::atomic<int> streams_{0};
};

}  // namespace ffrig::view
