#pragma once
// SIGINT / SIGTERM for `dualmap batch`: while an InterruptHandler lives, the first of those
// signals only raises a flag (the batch stops taking new scans, finishes or discards the ones
// in flight, removes their temporaries and writes its report); the handler then resets itself,
// so a second Ctrl-C ends the process at once.
#include <atomic>

namespace dualmap::batch {

class InterruptHandler {
 public:
  /// Installs the handlers (sigaction, SA_RESETHAND) and clears the flag.
  InterruptHandler();
  /// Restores the handlers that were there before.
  ~InterruptHandler();
  InterruptHandler(const InterruptHandler&) = delete;
  InterruptHandler& operator=(const InterruptHandler&) = delete;

  /// Raised by the first SIGINT or SIGTERM (pass to BatchConfig::stop).
  std::atomic<bool>& flag();
  /// The signal that raised the flag (SIGINT, SIGTERM), 0 when none came.
  int signal_number() const;
};

/// "SIGINT", "SIGTERM", or "a signal" for any other.
const char* signal_name(int sig);

}  // namespace dualmap::batch
