// A trace of a run as Chrome trace-event JSON (opens in Perfetto and chrome://tracing): one
// complete event ("ph": "X") per stage and pair, on one track per host worker thread and one
// per device queue, naming the pair and its members' labels. Off (no Trace), nothing is
// recorded; on, a span costs one clock read at each end and a short locked append.
#pragma once

#include <cstddef>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

namespace surfdiff {

class Trace {
public:
  Trace();
  // Microseconds since the trace began.
  double now_us() const;
  // A span of stage `name` for pair (source, target) on the calling thread's host track.
  void host_span(const std::string& name, const std::string& pair, double begin_us, double end_us);
  // A span on device d's track (from the enqueue to the completion of its commands).
  void device_span(int device, const std::string& device_name, const std::string& name,
                   const std::string& pair, double begin_us, double end_us);
  // Fraction of [0, wall_us] in which device d had at least one span.
  double busy_fraction(int device, double wall_us) const;
  std::size_t spans() const;
  // The JSON document ({"traceEvents": [...], "displayTimeUnit": "ms"}).
  std::string json() const;

private:
  struct Span {
    std::string name, pair;
    int track;  // >= 0: host worker; < 0: device -1 - track
    double begin, end;
  };
  int host_track();  // under mutex_
  mutable std::mutex mutex_;
  double start_;
  std::vector<Span> spans_;
  std::unordered_map<std::thread::id, int> host_tracks_;
  std::unordered_map<int, std::string> device_names_;
};

}  // namespace surfdiff
