// The host's signal policy for a run: SIGINT and SIGTERM become a stop request on the run's
// StopToken, so the run loop stops at the next tick and the outputs are still written.
#pragma once

#include <signal.h>

#include "cropnav/core/run_loop.hpp"

namespace cropnav::tools {

/// While it lives, SIGINT and SIGTERM call token.request(signal); a second signal of the same
/// kind takes the default action (kills the process), for a run stuck inside a plugin. The
/// previous handlers are restored on destruction. One at a time per process.
class StopOnSignals {
 public:
  explicit StopOnSignals(StopToken& token);
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction previous_sigint_ {};
  struct sigaction previous_sigterm_ {};
};

}  // namespace cropnav::tools
