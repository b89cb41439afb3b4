#pragma once
// SIGINT/SIGTERM as a request to stop at the next step boundary. While an InterruptGuard lives the
// handler only records the signal; long loops poll interrupt_signal() and unwind with Interrupted,
// so temporaries are removed by the destructors on the way out. A second signal of the same kind
// kills the process the default way (a stuck loop can still be stopped).
#include <stdexcept>
#include <string>

namespace flockbox {

class InterruptGuard {
 public:
  InterruptGuard();   ///< installs the handlers (nested guards share the outermost one's)
  ~InterruptGuard();  ///< the outermost guard restores the previous handlers and clears the flag
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

/// 0, or the signal (SIGINT, SIGTERM) received since the outermost guard was installed.
int interrupt_signal();

/// Thrown at a step boundary after SIGINT/SIGTERM. exit_code() = 128 + signal (130, 143).
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }
  int exit_code() const { return 128 + signal_; }

 private:
  int signal_;
};

/// "SIGINT" / "SIGTERM" / "signal N".
std::string signal_name(int signal);

}  // namespace flockbox
