// The stage timers' clock: milliseconds on the steady clock (differences only).
#pragma once

#include <chrono>

namespace surfdiff {

inline double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace surfdiff
