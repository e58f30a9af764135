// Cooperative cancellation for long runs: SIGINT/SIGTERM stop new work, work in flight finishes.
#pragma once

#include <atomic>

namespace surfdiff {

class Interrupter {
public:
  bool interrupted() const { return flag_.load(std::memory_order_relaxed); }
  void interrupt() { flag_.store(true, std::memory_order_relaxed); }
  // Routes SIGINT and SIGTERM of this process to `target` (one at a time; nullptr restores the
  // default handlers). A second signal while interrupted ends the process at once.
  static void install_signal_handlers(Interrupter* target);
  // The signal that interrupted, or 0.
  static int last_signal();

private:
  std::atomic<bool> flag_{false};
};

}  // namespace surfdiff
