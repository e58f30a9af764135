#include "graph/progress.hpp"

#include <unistd.h>

#include <chrono>

namespace surfdiff {

namespace {
double seconds_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}
std::string clock_text(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  const long t = long(s + 0.5);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}
}  // namespace

Progress::Progress(std::size_t total, std::size_t already, std::string unit, std::FILE* out)
    : total_(total), already_(already), unit_(std::move(unit)), out_(out),
      tty_(out && ::isatty(::fileno(out))), start_(seconds_now()) {}

void Progress::update(std::size_t done, std::size_t failed) {
  last_done_ = done;
  failed_ = failed;
  const double now = seconds_now();
  // A terminal redraws up to 10 times a second; a log gets a line every 10 s.
  if (now - last_print_ < (tty_ ? 0.1 : 10.0) && already_ + done < total_) return;
  last_print_ = now;
  print(done, false);
}

void Progress::finish() {
  if (!out_) return;
  // A log already has its last line when the final update printed one.
  if (tty_ || last_printed_ != last_done_) print(last_done_, true);
}

void Progress::print(std::size_t done, bool final_line) {
  if (!out_) return;
  last_printed_ = done;
  const double elapsed = seconds_now() - start_;
  const double rate = elapsed > 0 ? double(done) / elapsed : 0;
  const std::size_t have = already_ + done;
  const double eta = rate > 0 ? double(total_ - have) / rate : -1;
  char failed[48] = "";
  if (failed_) std::snprintf(failed, sizeof failed, ", %zu failed", failed_);
  const char* note = note_.c_str();
  if (tty_) {
    const int width = 30;
    const int fill = total_ ? int(double(width) * double(have) / double(total_)) : width;
    std::string bar(std::size_t(fill), '=');
    if (fill < width) bar += '>', bar += std::string(std::size_t(width - fill - 1), ' ');
    std::fprintf(out_, "\r[%s] %zu/%zu %s%s  %.2f %s/s  ETA %s %s", bar.c_str(), have, total_,
                 unit_.c_str(), failed, rate, unit_.c_str(), clock_text(eta).c_str(), note);
    if (final_line) std::fprintf(out_, "\n");
  } else {
    std::fprintf(out_, "progress: %zu/%zu %s done%s, %.2f %s/s, elapsed %s, ETA %s%s%s\n", have, total_,
                 unit_.c_str(), failed, rate, unit_.c_str(), clock_text(elapsed).c_str(),
                 clock_text(eta).c_str(), *note ? ", " : "", note);
  }
  std::fflush(out_);
}

}  // namespace surfdiff
