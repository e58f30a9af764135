#include "graph/interrupter.hpp"

#include <csignal>
#include <unistd.h>

namespace surfdiff {

namespace {
std::atomic<Interrupter*> g_target{nullptr};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
  if (g_signal != 0) _exit(128 + sig);  // second signal: give up at once
  g_signal = sig;
  if (Interrupter* t = g_target.load()) t->interrupt();
}
}  // namespace

void Interrupter::install_signal_handlers(Interrupter* target) {
  g_target.store(target);
  if (target) g_signal = 0;  // restoring the defaults keeps last_signal() for the caller
  struct sigaction sa {};
  sa.sa_handler = target ? on_signal : SIG_DFL;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int Interrupter::last_signal() { return int(g_signal); }

}  // namespace surfdiff
