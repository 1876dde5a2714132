// metrics.cpp: Prometheus text exposition of the server's counters.
#include "metrics.h"

#include "protocol.h"

#include "core/backend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pond {
namespace {

std::string num(double v) { return shown_number(v, 9); }

std::string label_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '\\' || c == '"') o.push_back('\\');
        if (c == '\n') { o += "\\n"; continue; }
        o.push_back(c);
    }
    return o;
}

} // namespace

void histogram::observe(double v) {
    std::size_t i = 0;
    while (i < bounds_.size() && v > bounds_[i]) ++i;
    ++counts_[i];
    sum_ += v;
    ++count_;
}

void histogram::write(std::string& out, const std::string& name, const std::string& labels) const {
    std::uint64_t cum = 0;
    std::string sep = labels.empty() ? "" : labels + ",";
    for (std::size_t i = 0; i < bounds_.size(); ++i) {
        cum += counts_[i];
        out += name + "_bucket{" + sep + "le=\"" + num(bounds_[i]) + "\"} " + std::to_string(cum) + "\n";
    }
    cum += counts_.back();
    out += name + "_bucket{" + sep + "le=\"+Inf\"} " + std::to_string(cum) + "\n";
    std::string l = labels.empty() ? "" : "{" + labels + "}";
    out += name + "_sum" + l + " " + num(sum_) + "\n";
    out += name + "_count" + l + " " + std::to_string(count_) + "\n";
}

void metrics::frame_rendered(double ms, const std::vector<pass_time>& passes) {
    std::lock_guard lk(mu_);
    ++frames_rendered_;
    frame_seconds_.observe(ms / 1000);
    for (auto& p : passes) {
        auto it = pass_seconds_.find(p.name);
        if (it == pass_seconds_.end())
            it = pass_seconds_.emplace(p.name, histogram({0.0001, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.5, 1})).first;
        it->second.observe(p.ms / 1000);
    }
}

void metrics::frame_encoded(double ms) {
    std::lock_guard lk(mu_);
    encode_seconds_.observe(ms / 1000);
}

void metrics::frame_bytes(const std::string& encoding, std::size_t bytes) {
    std::lock_guard lk(mu_);
    auto it = frame_bytes_.find(encoding);
    if (it == frame_bytes_.end())
        it = frame_bytes_.emplace(encoding, histogram({8e3, 16e3, 25e3, 32e3, 60e3, 100e3, 150e3, 250e3, 500e3, 1e6}))
                 .first;
    it->second.observe(static_cast<double>(bytes));
}

void metrics::viewer_rate_changed(double delta) {
    double v = bytes_per_second_.load();
    while (!bytes_per_second_.compare_exchange_weak(v, v + delta)) {
    }
}

void metrics::rest_render(double ms) {
    std::lock_guard lk(mu_);
    rest_seconds_.observe(ms / 1000);
}

void metrics::rest_response(int status) {
    std::lock_guard lk(mu_);
    ++responses_[status];
}

void metrics::error(const std::string& code) {
    std::lock_guard lk(mu_);
    ++errors_[code];
}

std::string metrics::text(const std::string& backend) const {
    std::lock_guard lk(mu_);
    std::string o;
    // "# HELP name help" and "# TYPE name type", then the caller's samples.
    auto family = [&o](const char* name, const char* type, const char* help) {
        o += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
    };
    auto one = [&](const char* name, const char* type, const char* help, long long v) {
        family(name, type, help);
        o += std::string(name) + " " + std::to_string(v) + "\n";
    };
    family("pond_frames_rendered_total", "counter", "Live pond frames rendered.");
    o += "pond_frames_rendered_total{backend=\"" + label_escape(backend) + "\"} " + std::to_string(frames_rendered_) + "\n";
    family("pond_frame_seconds", "histogram", "Time to render one live frame (all passes).");
    frame_seconds_.write(o, "pond_frame_seconds", "");
    family("pond_pass_seconds", "histogram", "Time of one render pass, by pass name.");
    for (auto& [name, h] : pass_seconds_) h.write(o, "pond_pass_seconds", "pass=\"" + label_escape(name) + "\"");
    family("pond_encode_seconds", "histogram", "Time to tone-map and PNG-encode one live frame for one (view, size, encoding).");
    encode_seconds_.write(o, "pond_encode_seconds", "");
    family("pond_rest_render_seconds", "histogram", "Time of a REST render, render and encode.");
    rest_seconds_.write(o, "pond_rest_render_seconds", "");
    one("pond_viewers", "gauge", "WebSocket viewers connected.", viewers.load());
    one("pond_ponds", "gauge", "Ponds alive.", ponds.load());
    one("pond_frames_sent_total", "counter", "Frame messages written to viewers.", frames_sent.load());
    one("pond_frames_dropped_total", "counter", "Frames replaced in a viewer's slot before it could be sent.",
        frames_dropped.load());
    one("pond_viewer_stalls_total", "counter",
        "Viewers owed a frame that nothing was sending (a server bug; the log says where).", viewer_stalls.load());
    one("pond_ws_messages_total", "counter", "Text messages received from viewers.", ws_messages.load());
    family("pond_ws_sent_bytes_total", "counter", "WebSocket payload bytes written to viewers, frames and text.");
    o += "pond_ws_sent_bytes_total{kind=\"frame\"} " + std::to_string(ws_frame_bytes_.load()) + "\n";
    o += "pond_ws_sent_bytes_total{kind=\"text\"} " + std::to_string(ws_text_bytes_.load()) + "\n";
    // Each viewer's rate over its last stats interval (about a second), summed.
    const double rate = std::max(0.0, bytes_per_second_.load());
    const int n = viewers.load();
    family("pond_ws_sent_bytes_per_second", "gauge", "Bytes a second written to all viewers (each over its last second).");
    o += "pond_ws_sent_bytes_per_second " + std::to_string(std::llround(rate)) + "\n";
    family("pond_ws_sent_bytes_per_viewer_per_second", "gauge", "pond_ws_sent_bytes_per_second over the viewers.");
    o += "pond_ws_sent_bytes_per_viewer_per_second " + std::to_string(n > 0 ? std::llround(rate / n) : 0) + "\n";
    family("pond_frame_bytes", "histogram", "Bytes of one encoded live frame message for one look, by encoding.");
    for (auto& [enc, h] : frame_bytes_) h.write(o, "pond_frame_bytes", "encoding=\"" + label_escape(enc) + "\"");
    one("pond_refinements_total", "counter", "Refined frames of still ponds sent to their viewers.",
        refinements_sent.load());
    one("pond_refinements_stopped_total", "counter",
        "Refinements stopped before they were sent (the water moved, a deadline, a failure).",
        refinements_stopped.load());
    family("pond_errors_total", "counter", "Errors answered to clients, by code.");
    for (auto& [code, n] : errors_) o += "pond_errors_total{code=\"" + label_escape(code) + "\"} " + std::to_string(n) + "\n";
    family("pond_http_responses_total", "counter", "HTTP responses, by status.");
    for (auto& [st, n] : responses_) o += "pond_http_responses_total{status=\"" + std::to_string(st) + "\"} " + std::to_string(n) + "\n";
    return o;
}

metrics& server_metrics() {
    static metrics m;
    return m;
}

} // namespace pond
