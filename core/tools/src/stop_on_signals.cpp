// See stop_on_signals.hpp.
#include "cropnav/tools/stop_on_signals.hpp"

#include <atomic>

namespace cropnav::tools {
namespace {
// The stop token of the run in progress, for the signal handler.
std::atomic<StopToken*> g_stop_token{nullptr};

extern "C" void request_stop(int signal_number) {
  if (StopToken* token = g_stop_token.load()) token->request(signal_number);
}
}  // namespace

StopOnSignals::StopOnSignals(StopToken& token) {
  g_stop_token.store(&token);
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // the second signal takes the default action
  sigaction(SIGINT, &action, &previous_sigint_);
  sigaction(SIGTERM, &action, &previous_sigterm_);
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &previous_sigint_, nullptr);
  sigaction(SIGTERM, &previous_sigterm_, nullptr);
  g_stop_token.store(nullptr);
}

}  // namespace cropnav::tools
