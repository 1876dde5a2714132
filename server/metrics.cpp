// metrics.cpp: Prometheus text exposition of the server's counters.
#include "metrics.h"

#include "core/backend.h"

#include <cstdio>

namespace pond {
namespace {

std::string num(double v) {
    char b[48];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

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
    o += "# HELP pond_frames_rendered_total Live pond frames rendered.\n# TYPE pond_frames_rendered_total counter\n";
    o += "pond_frames_rendered_total{backend=\"" + label_escape(backend) + "\"} " + std::to_string(frames_rendered_) + "\n";
    o += "# HELP pond_frame_seconds Time to render one live frame (all passes).\n# TYPE pond_frame_seconds histogram\n";
    frame_seconds_.write(o, "pond_frame_seconds", "");
    o += "# HELP pond_pass_seconds Time of one render pass, by pass name.\n# TYPE pond_pass_seconds histogram\n";
    for (auto& [name, h] : pass_seconds_) h.write(o, "pond_pass_seconds", "pass=\"" + label_escape(name) + "\"");
    o += "# HELP pond_encode_seconds Time to tone-map and PNG-encode one live frame for one (view, size).\n# TYPE pond_encode_seconds histogram\n";
    encode_seconds_.write(o, "pond_encode_seconds", "");
    o += "# HELP pond_rest_render_seconds Time of a REST render, render and encode.\n# TYPE pond_rest_render_seconds histogram\n";
    rest_seconds_.write(o, "pond_rest_render_seconds", "");
    o += "# HELP pond_viewers WebSocket viewers connected.\n# TYPE pond_viewers gauge\n";
    o += "pond_viewers " + std::to_string(viewers.load()) + "\n";
    o += "# HELP pond_ponds Ponds alive.\n# TYPE pond_ponds gauge\n";
    o += "pond_ponds " + std::to_string(ponds.load()) + "\n";
    o += "# HELP pond_frames_sent_total Frame messages written to viewers.\n# TYPE pond_frames_sent_total counter\n";
    o += "pond_frames_sent_total " + std::to_string(frames_sent.load()) + "\n";
    o += "# HELP pond_frames_dropped_total Frames replaced in a viewer's slot before it could be sent.\n# TYPE pond_frames_dropped_total counter\n";
    o += "pond_frames_dropped_total " + std::to_string(frames_dropped.load()) + "\n";
    o += "# HELP pond_viewer_stalls_total Viewers owed a frame that nothing was sending (a server bug; the log says where).\n# TYPE pond_viewer_stalls_total counter\n";
    o += "pond_viewer_stalls_total " + std::to_string(viewer_stalls.load()) + "\n";
    o += "# HELP pond_ws_messages_total Text messages received from viewers.\n# TYPE pond_ws_messages_total counter\n";
    o += "pond_ws_messages_total " + std::to_string(ws_messages.load()) + "\n";
    o += "# HELP pond_errors_total Errors answered to clients, by code.\n# TYPE pond_errors_total counter\n";
    for (auto& [code, n] : errors_) o += "pond_errors_total{code=\"" + label_escape(code) + "\"} " + std::to_string(n) + "\n";
    o += "# HELP pond_http_responses_total HTTP responses, by status.\n# TYPE pond_http_responses_total counter\n";
    for (auto& [st, n] : responses_) o += "pond_http_responses_total{status=\"" + std::to_string(st) + "\"} " + std::to_string(n) + "\n";
    return o;
}

metrics& server_metrics() {
    static metrics m;
    return m;
}

} // namespace pond
