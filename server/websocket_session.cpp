// websocket_session.cpp: protocol v1 on one WebSocket connection (see
// proto/ws/README.md): hello, impulses, scene patches, view changes, acks,
// pause/resume, and the frames and broadcasts going the other way.
#include "websocket_session.h"

#include "frame_encoder.h"
#include "log.h"
#include "metrics.h"
#include "session_util.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

#include <algorithm>
#include <cstdlib>
#include <thread>

namespace pond {

namespace websocket = beast::websocket;
namespace http = beast::http;

namespace {

constexpr std::size_t text_queue_limit = 256; // broadcasts and replies waiting; oldest dropped past this
constexpr auto close_handshake_timeout = std::chrono::seconds(1); // waiting for the peer's close frame
constexpr std::size_t ack_window = 2;         // frames written and not yet acked, in ack mode
constexpr auto hello_deadline = std::chrono::seconds(10);

// Fault switch POND_FAULT_HELLO_DELAY_MS=N (docs/reliability.md): the
// session stalls N ms right after writing its hello, so that a REST impulse
// lands while the viewer already holds the hello. It widens the window in
// which a viewer that joined after its hello missed that impulse (issue 12).
void hello_fault_delay() {
    static const int ms = [] {
        const char* v = std::getenv("POND_FAULT_HELLO_DELAY_MS");
        return v ? std::clamp(std::atoi(v), 0, 10000) : 0;
    }();
    if (ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

// Fault switch POND_FAULT_LOSE_WRITE_KICK=1 (docs/reliability.md): a frame
// put in the slot does not start a write, the kind of slip that would leave
// a viewer without frames for good; the watchdog in on_timer must find it.
bool lose_write_kick() {
    static const bool on = std::getenv("POND_FAULT_LOSE_WRITE_KICK") != nullptr;
    return on;
}

} // namespace

websocket_session::websocket_session(tcp::socket&& socket, std::shared_ptr<server_state> state,
                                     std::string pond_name, std::string query_token, std::string peer)
    : ws_(std::move(socket)), timer_(ws_.get_executor()), state_(std::move(state)),
      pond_name_(std::move(pond_name)), query_token_(std::move(query_token)), peer_(std::move(peer)),
      opened_(std::chrono::steady_clock::now()) {
    prefs_.fps = state_->cfg.limits.default_fps;
    server_metrics().viewers = state_->viewers.load();
}

websocket_session::~websocket_session() {
    leave("closed");
    state_->remove_session(session_id_);
    server_metrics().viewers = --state_->viewers;
}

// Beast's suggested server timeouts (handshake 30 s, keep-alive pings), with
// the idle time from limits.ws_idle_timeout_s (default 300 s, as suggested).
static websocket::stream_base::timeout timeouts(const server_limits& lim) {
    auto to = websocket::stream_base::timeout::suggested(beast::role_type::server);
    to.idle_timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(lim.ws_idle_timeout_s));
    return to;
}

void websocket_session::run(http::request<http::string_body> req) {
    session_id_ = state_->add_session(weak_from_this());
    // A half-open viewer that answers no ping is closed after the idle time.
    ws_.set_option(timeouts(state_->cfg.limits));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
        res.set(http::field::server, "pond");
    }));
    // Beast closes (1009) above this; between ws_max_message and it we answer an error instead.
    ws_.read_message_max(std::max<std::size_t>(state_->cfg.limits.ws_max_message * 16, 65536));
    ws_.async_accept(req, beast::bind_front_handler(&websocket_session::on_accept, shared_from_this()));
}

void websocket_session::on_accept(beast::error_code ec) {
    if (ec) {
        if (!quiet(ec)) log_line("websocket accept from " + peer_ + " failed: " + ec.message());
        return;
    }
    if (state_->stopping) return do_close(websocket::close_code::going_away, "server is stopping");
    arm_timer();
    do_read();
}

void websocket_session::do_read() {
    ws_.async_read(buffer_, beast::bind_front_handler(&websocket_session::on_read, shared_from_this()));
}

void websocket_session::on_read(beast::error_code ec, std::size_t bytes) {
    if (ec) {
        if (ec == websocket::error::message_too_big)
            log_line("viewer " + std::to_string(viewer_id_) + " (" + peer_ + "): message too big, closed");
        else if (!quiet(ec))
            log_line("viewer " + std::to_string(viewer_id_) + " (" + peer_ + "): read failed: " + ec.message());
        leave(ec == websocket::error::closed ? "closed by the client" : ec.message());
        dead_ = true; // a timer handler already queued must not re-arm it
        timer_.cancel();
        return;
    }
    server_metrics().ws_messages++;
    if (!ws_.got_text()) {
        send_error("bad_request", "message: binary messages are not accepted, send JSON text", "");
    } else if (bytes > state_->cfg.limits.ws_max_message) {
        send_error("message_too_large",
                   "message: " + std::to_string(bytes) + " bytes, the limit is " +
                       std::to_string(state_->cfg.limits.ws_max_message),
                   "");
    } else {
        auto data = buffer_.data();
        try {
            handle(std::string_view(static_cast<const char*>(data.data()), data.size()));
        } catch (const std::exception& e) {
            // Defence in depth: the viewer gets an error, the server keeps serving.
            log_line("error: viewer " + std::to_string(viewer_id_) + " (" + peer_ + "): internal error: " +
                     clip_utf8(e.what(), 200));
            send_error("internal_error", "server: internal error while handling this message", "");
        }
    }
    buffer_.consume(buffer_.size());
    if (closing_) return;
    do_read();
}

void websocket_session::handle(std::string_view text) {
    const auto& lim = state_->cfg.limits;
    client_message m;
    try {
        m = parse_client_message(text, lim.max_fps);
    } catch (const proto_error& e) {
        return send_error(e.code(), e.what(), e.field());
    }
    if (!joined_ && m.type != client_type::hello)
        return send_error("hello_required", "type: the first message must be a hello", "type");
    try {
        switch (m.type) {
        case client_type::hello:
            if (joined_) return send_error("bad_request", "type: hello was already received", "type");
            return on_hello(m);
        case client_type::impulse:
            if (!impulses_.take(lim.impulse_rate))
                return send_error("rate_limited",
                                  "impulse: more than " + std::to_string(static_cast<int>(lim.impulse_rate)) +
                                      " impulses per second",
                                  "type");
            pond_->add_impulse(m.imp, viewer_id_);
            return;
        case client_type::scene:
            pond_->apply_patch(m.scene_patch, viewer_id_);
            log_line("viewer " + std::to_string(viewer_id_) + " changed the scene of pond " + pond_name_);
            return;
        case client_type::view:
            if (m.view.v) prefs_.v = *m.view.v;
            if (m.view.size) prefs_.size = *m.view.size;
            if (m.view.fps) prefs_.fps = *m.view.fps;
            if (m.view.camera) prefs_.camera = *m.view.camera;
            pond_->update_viewer(viewer_id_, prefs_);
            return;
        case client_type::ack:
            if (m.frame > last_written_frame_)
                return send_error("bad_request",
                                  "frame: ack of frame " + std::to_string(m.frame) + ", the last frame sent is " +
                                      std::to_string(last_written_frame_),
                                  "frame");
            ack_mode_ = true;
            while (!unacked_.empty() && unacked_.front() <= m.frame) unacked_.pop_front();
            return do_write();
        case client_type::pause:
        case client_type::resume:
            prefs_.paused = m.type == client_type::pause;
            if (prefs_.paused) {
                frame_slot_.reset();
                slot_full_ = false;
            }
            pond_->update_viewer(viewer_id_, prefs_);
            return;
        }
    } catch (const proto_error& e) {
        send_error(e.code(), e.what(), e.field());
    }
}

void websocket_session::on_hello(const client_message& m) {
    const auto& cfg = state_->cfg;
    if (!cfg.token.empty() && !token_ok(cfg.token, m.token.value_or(query_token_))) {
        server_metrics().error("unauthorized");
        send_text(ws_error_json("unauthorized", "token: missing or wrong", "token"));
        return do_close(websocket::close_code::policy_error, "unauthorized");
    }
    if (m.view.v) prefs_.v = *m.view.v;
    if (m.view.size) prefs_.size = *m.view.size;
    if (m.view.fps) prefs_.fps = *m.view.fps;
    if (m.view.camera) prefs_.camera = *m.view.camera;
    if (m.encoding) prefs_.encoding = *m.encoding;
    viewer_id_ = state_->next_viewer++;
    pond_ = state_->ponds->get_or_create(pond_name_);
    joined_ = true;
    const auto& lim = cfg.limits;
    // Join first, and take the hello's scene in the same step: an impulse that
    // lands from now on reaches this viewer as a message, queued on this
    // strand after the hello (see live_pond::join).
    nlohmann::json hello = pond_->join(viewer_id_, weak_from_this(), prefs_);
    hello["type"] = "hello";
    hello["version"] = protocol_version;
    hello["viewer"] = viewer_id_;
    hello["renderer"] = {{"backend", state_->render->backend_name()}, {"name", state_->render->renderer_name()}};
    hello["view"] = {{"view", std::string(to_string(prefs_.v))}, {"size", prefs_.size}, {"fps", prefs_.fps}};
    if (prefs_.camera) hello["view"]["camera"] = to_json(*prefs_.camera);
    hello["view"]["encoding"] = std::string(to_string(prefs_.encoding));
    if (prefs_.encoding == frame_encoding::ramp8) hello["ramps"] = ramps_json(); // what colours its frames
    hello["limits"] = {{"max_message_bytes", lim.ws_max_message}, {"impulses_per_second", lim.impulse_rate},
                       {"max_fps", lim.max_fps}, {"size", {min_live_frame_side, max_live_frame_side}},
                       {"live_max_grid", lim.live_max_grid}, {"max_pond_impulses", lim.max_pond_impulses},
                       {"error_burst", lim.error_burst}, {"error_window_s", lim.error_window_s}};
    send_text(hello.dump());
    hello_fault_delay();
    log_line("viewer " + std::to_string(viewer_id_) + " (" + peer_ + ") joined pond " + pond_name_ + " (" +
             std::to_string(pond_->viewer_count()) + " viewers, " + std::to_string(state_->viewers.load()) +
             " in all)");
}

void websocket_session::leave(const std::string& why) {
    if (!joined_ || left_) return;
    left_ = true;
    pond_->leave(viewer_id_);
    server_metrics().viewer_rate_changed(-last_rate_);
    last_rate_ = 0;
    log_line("viewer " + std::to_string(viewer_id_) + " left pond " + pond_name_ + " (" + why + "; " +
             std::to_string(frames_sent_) + " frames sent, " + std::to_string(frames_dropped_.load()) + " dropped, " +
             std::to_string(bytes_sent_) + " bytes)");
}

void websocket_session::deliver_frame(shared_msg msg, std::uint64_t frame_no) {
    net::post(ws_.get_executor(), [self = shared_from_this(), msg = std::move(msg), frame_no]() mutable {
        if (self->closing_ || self->prefs_.paused) return;
        if (self->frame_slot_) {
            ++self->frames_dropped_;
            server_metrics().frames_dropped++;
        }
        self->frame_slot_ = std::move(msg);
        self->slot_frame_ = frame_no;
        self->slot_full_ = true;
        if (!lose_write_kick()) self->do_write();
    });
}

void websocket_session::frame_skipped() {
    ++frames_dropped_;
    server_metrics().frames_dropped++;
}

void websocket_session::deliver_text(shared_msg msg) {
    net::post(ws_.get_executor(), [self = shared_from_this(), msg = std::move(msg)]() mutable {
        if (self->closing_) return;
        if (self->texts_.size() >= text_queue_limit) {
            self->texts_.pop_front();
            ++self->texts_dropped_;
        }
        self->texts_.push_back(std::move(msg));
        self->do_write();
    });
}

void websocket_session::send_text(std::string text) {
    if (closing_) return;
    texts_.push_back(std::make_shared<const std::string>(std::move(text)));
    do_write();
}

void websocket_session::send_error(const std::string& code, const std::string& message,
                                   const std::string& field) {
    server_metrics().error(code);
    send_text(ws_error_json(code, message, field));
    if (code == "rate_limited") return; // a fast clicker is throttled, not abusive
    const auto& lim = state_->cfg.limits;
    auto now = std::chrono::steady_clock::now();
    errors_.push_back(now);
    while (!errors_.empty() && now - errors_.front() > std::chrono::duration<double>(lim.error_window_s))
        errors_.pop_front();
    if (static_cast<int>(errors_.size()) >= lim.error_burst) {
        log_line("viewer " + std::to_string(viewer_id_) + " (" + peer_ + "): " + std::to_string(errors_.size()) +
                 " invalid messages, closing");
        do_close(websocket::close_code::policy_error, "too many invalid messages");
    }
}

void websocket_session::do_write() {
    if (writing_ || closing_ || dead_) return;
    bool frame = false;
    if (!texts_.empty()) {
        in_flight_ = std::move(texts_.front());
        texts_.pop_front();
    } else if (frame_slot_ && (!ack_mode_ || unacked_.size() < ack_window)) {
        in_flight_ = std::move(frame_slot_);
        frame_slot_.reset();
        slot_full_ = false;
        in_flight_frame_ = slot_frame_;
        // Counted when the write starts: the client may ack it before on_write runs.
        last_written_frame_ = in_flight_frame_;
        unacked_.push_back(in_flight_frame_);
        if (unacked_.size() > 64) unacked_.pop_front(); // before the first ack: keep it bounded
        frame = true;
    } else {
        return;
    }
    writing_ = true;
    ws_.binary(frame);
    ws_.async_write(net::buffer(*in_flight_),
                    beast::bind_front_handler(&websocket_session::on_write, shared_from_this(), frame));
}

void websocket_session::on_write(bool was_frame, beast::error_code ec, std::size_t bytes) {
    writing_ = false;
    in_flight_.reset();
    if (ec) {
        if (!quiet(ec)) log_line("viewer " + std::to_string(viewer_id_) + ": write failed: " + ec.message());
        dead_ = true; // nothing more is written; the read fails too and ends the session
        return;
    }
    bytes_sent_ += bytes;
    server_metrics().bytes_sent(was_frame, bytes);
    if (was_frame) {
        ++frames_sent_;
        server_metrics().frames_sent++;
    }
    do_write();
}

void websocket_session::do_close(websocket::close_code code, const std::string& reason) {
    if (closing_) return;
    closing_ = true;
    texts_.clear();
    frame_slot_.reset();
    timer_.cancel();
    // The peer's close frame is awaited for a second, not Beast's suggested
    // 30 s: a viewer that no longer reads must not hold a shutdown (or a
    // socket the server has given up on) until the grace period runs out.
    auto to = timeouts(state_->cfg.limits);
    to.handshake_timeout = close_handshake_timeout;
    ws_.set_option(to);
    ws_.async_close(websocket::close_reason(code, reason),
                    beast::bind_front_handler(&websocket_session::on_close, shared_from_this()));
}

void websocket_session::on_close(beast::error_code ec) {
    if (ec && !quiet(ec)) log_line("viewer " + std::to_string(viewer_id_) + ": close failed: " + ec.message());
    leave("closed by the server");
}

void websocket_session::shutdown() {
    net::dispatch(ws_.get_executor(), [self = shared_from_this()] {
        self->do_close(websocket::close_code::going_away, "server is stopping");
    });
}

void websocket_session::arm_timer() {
    timer_.expires_after(std::chrono::seconds(1));
    timer_.async_wait(beast::bind_front_handler(&websocket_session::on_timer, shared_from_this()));
}

void websocket_session::on_timer(beast::error_code ec) {
    if (ec || closing_ || dead_) return;
    auto now = std::chrono::steady_clock::now();
    // The watchdog's half on this strand: a frame or text waiting with no
    // write in flight (and no ack awaited) is one that nothing would send.
    // do_write runs after every push, so this is a bug: log, count, send.
    bool ack_blocked = ack_mode_ && unacked_.size() >= ack_window;
    if (!writing_ && ((frame_slot_ && !ack_blocked) || !texts_.empty())) {
        ++server_metrics().viewer_stalls;
        log_line("warning: viewer " + std::to_string(viewer_id_) + ": " + (frame_slot_ ? "a frame" : "a text") +
                 " waited with no write in flight: a stall, counted in pond_viewer_stalls_total");
        do_write();
    }
    if (!joined_) {
        if (now - opened_ > hello_deadline)
            return do_close(websocket::close_code::policy_error, "no hello within 10 s");
        return arm_timer();
    }
    double dt = last_stats_ == std::chrono::steady_clock::time_point{}
                    ? std::chrono::duration<double>(now - opened_).count()
                    : std::chrono::duration<double>(now - last_stats_).count();
    last_stats_ = now;
    // Bytes a second to this viewer since the last stats (frames and text).
    const double rate = dt > 0 ? static_cast<double>(bytes_sent_ - bytes_at_last_stats_) / dt : 0.0;
    bytes_at_last_stats_ = bytes_sent_;
    server_metrics().viewer_rate_changed(rate - last_rate_);
    last_rate_ = rate;
    nlohmann::json s = {{"type", "stats"},
                        {"fps", dt > 0 ? (frames_sent_ - sent_at_last_stats_) / dt : 0.0},
                        {"pond_fps", pond_->render_fps()},
                        {"viewers", pond_->viewer_count()},
                        {"frames_sent", frames_sent_},
                        {"frames_dropped", frames_dropped_.load()},
                        {"bytes_sent", bytes_sent_},
                        {"bytes_per_second", rate},
                        {"render_ms", pond_->render_ms()},
                        {"schedule", pond_->schedule_json()}};
    sent_at_last_stats_ = frames_sent_;
    // A viewer that does not read stops getting stats before its text queue fills.
    if (texts_.size() < text_queue_limit / 2) send_text(s.dump());
    arm_timer();
}

} // namespace pond
