// metrics.h: the counters and histograms behind GET /metrics (Prometheus
// text format 0.0.4). One process-wide instance; every call is thread-safe.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace pond {

struct pass_time;

class histogram {
  public:
    explicit histogram(std::vector<double> bounds) : bounds_(std::move(bounds)), counts_(bounds_.size() + 1) {}
    void observe(double v);
    void write(std::string& out, const std::string& name, const std::string& labels) const;

  private:
    std::vector<double> bounds_;
    std::vector<std::uint64_t> counts_;
    double sum_ = 0;
    std::uint64_t count_ = 0;
};

class metrics {
  public:
    void frame_rendered(double ms, const std::vector<pass_time>& passes);
    void frame_encoded(double ms);
    void rest_render(double ms);
    void rest_response(int status);
    void error(const std::string& code);
    // A frame message encoded for one look: its bytes, by encoding (rgb, ramp8).
    void frame_bytes(const std::string& encoding, std::size_t bytes);
    // Bytes a viewer's socket wrote (WebSocket payload), frames or text.
    void bytes_sent(bool frame, std::size_t bytes) { (frame ? ws_frame_bytes_ : ws_text_bytes_) += bytes; }
    // A viewer's bytes a second over its last stats interval replaces its
    // previous one (`delta` = new - old; minus the last on leaving): their sum
    // is the gauge pond_ws_sent_bytes_per_second.
    void viewer_rate_changed(double delta);
    std::atomic<std::uint64_t> frames_dropped{0};
    std::atomic<std::uint64_t> frames_sent{0};
    // A viewer owed a frame that nothing was sending (the watchdog's count;
    // every one is a server bug, logged where it was seen: docs/server.md).
    std::atomic<std::uint64_t> viewer_stalls{0};
    // Refined when still (docs/live.md): refinements sent, and stopped (a
    // click, a scene change, the deadline) or failed before they were.
    std::atomic<std::uint64_t> refinements_sent{0};
    std::atomic<std::uint64_t> refinements_stopped{0};
    std::atomic<int> viewers{0};
    std::atomic<int> ponds{0};
    std::atomic<std::uint64_t> ws_messages{0};

    std::string text(const std::string& backend) const;

  private:
    std::atomic<std::uint64_t> ws_frame_bytes_{0}, ws_text_bytes_{0};
    std::atomic<double> bytes_per_second_{0};
    mutable std::mutex mu_;
    std::uint64_t frames_rendered_ = 0;
    histogram frame_seconds_{{0.001, 0.0025, 0.005, 0.01, 0.02, 0.033, 0.05, 0.1, 0.25, 0.5, 1, 2.5}};
    histogram encode_seconds_{{0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1}};
    histogram rest_seconds_{{0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10}};
    std::map<std::string, histogram> pass_seconds_;
    std::map<std::string, histogram> frame_bytes_;
    std::map<int, std::uint64_t> responses_;
    std::map<std::string, std::uint64_t> errors_;
};

metrics& server_metrics();

} // namespace pond
