#include "graph/trace.hpp"

#include <algorithm>
#include <chrono>

#include <nlohmann/json.hpp>

namespace surfdiff {

namespace {

double clock_us() {
  using namespace std::chrono;
  return duration<double, std::micro>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace

Trace::Trace() : start_(clock_us()) {}

double Trace::now_us() const { return clock_us() - start_; }

int Trace::host_track() {
  const auto id = std::this_thread::get_id();
  auto it = host_tracks_.find(id);
  if (it == host_tracks_.end()) it = host_tracks_.emplace(id, int(host_tracks_.size())).first;
  return it->second;
}

void Trace::host_span(const std::string& name, const std::string& pair, double begin_us, double end_us) {
  std::lock_guard<std::mutex> lock(mutex_);
  spans_.push_back({name, pair, host_track(), begin_us, end_us});
}

void Trace::device_span(int device, const std::string& device_name, const std::string& name,
                        const std::string& pair, double begin_us, double end_us) {
  std::lock_guard<std::mutex> lock(mutex_);
  device_names_.emplace(device, device_name);
  spans_.push_back({name, pair, -1 - device, begin_us, end_us});
}

double Trace::busy_fraction(int device, double wall_us) const {
  std::vector<std::pair<double, double>> iv;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Span& s : spans_)
      if (s.track == -1 - device) iv.emplace_back(s.begin, s.end);
  }
  std::sort(iv.begin(), iv.end());
  double busy = 0, reach = 0;
  for (const auto& [b, e] : iv) {  // the union of the spans
    const double from = std::max(b, reach);
    if (e > from) busy += e - from;
    reach = std::max(reach, e);
  }
  return wall_us > 0 ? std::min(1.0, busy / wall_us) : 0.0;
}

std::size_t Trace::spans() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return spans_.size();
}

std::string Trace::json() const {
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json events = nlohmann::json::array();
  // Track names: pid 1 the host's worker threads, pid 2 the devices' queues.
  events.push_back({{"ph", "M"}, {"pid", 1}, {"name", "process_name"}, {"args", {{"name", "host"}}}});
  events.push_back({{"ph", "M"}, {"pid", 2}, {"name", "process_name"}, {"args", {{"name", "devices"}}}});
  for (const auto& [id, track] : host_tracks_)
    events.push_back({{"ph", "M"}, {"pid", 1}, {"tid", track}, {"name", "thread_name"},
                      {"args", {{"name", "host worker " + std::to_string(track)}}}});
  for (const auto& [d, name] : device_names_)
    events.push_back({{"ph", "M"}, {"pid", 2}, {"tid", d}, {"name", "thread_name"},
                      {"args", {{"name", "device " + std::to_string(d) + " queue (" + name + ")"}}}});
  for (const Span& s : spans_) {
    const bool host = s.track >= 0;
    events.push_back({{"ph", "X"}, {"name", s.name}, {"cat", host ? "host" : "device"},
                      {"pid", host ? 1 : 2}, {"tid", host ? s.track : -1 - s.track},
                      {"ts", s.begin}, {"dur", std::max(0.0, s.end - s.begin)},
                      {"args", {{"pair", s.pair}}}});
  }
  return nlohmann::json{{"traceEvents", events}, {"displayTimeUnit", "ms"}}.dump() + "\n";
}

}  // namespace surfdiff
