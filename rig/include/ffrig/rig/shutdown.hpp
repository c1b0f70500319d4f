// Shutdown on SIGINT/SIGTERM: the handlers only set a flag that the loops poll.
#pragma once

namespace ffrig::rig {

/// Installs SIGINT/SIGTERM handlers that only set a flag.
void install_shutdown_handlers();
bool shutdown_requested();
/// Sets the flag as if a signal had come (e.g. on a fatal error in a handler).
void request_shutdown();

}  // namespace ffrig::rig
