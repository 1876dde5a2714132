// websocket_session.h: one live viewer. It runs on its own strand, keeps one
// async_write in flight, queues text messages (bounded) and holds frames in a
// one-slot, latest-frame-wins box, so a slow viewer gets fewer frames and
// never a growing queue.
#pragma once

#include "server_state.h"

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <deque>
#include <memory>
#include <string>

namespace pond {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class websocket_session : public session_base,
                          public viewer_sink,
                          public std::enable_shared_from_this<websocket_session> {
  public:
    // `viewer_slot` is already counted in state->viewers; the session gives it back.
    websocket_session(tcp::socket&& socket, std::shared_ptr<server_state> state, std::string pond_name,
                      std::string query_token, std::string peer);
    ~websocket_session() override;
    void run(beast::http::request<beast::http::string_body> req);

    void deliver_frame(shared_msg msg, std::uint64_t frame_no) override;
    void deliver_text(shared_msg msg) override;
    bool wants_frame() const override { return !slot_full_.load(); }
    void frame_skipped() override;
    void shutdown() override;

  private:
    void on_accept(beast::error_code ec);
    void do_read();
    void on_read(beast::error_code ec, std::size_t bytes);
    void handle(std::string_view text);
    void on_hello(const client_message& m);
    void send_text(std::string text);
    void send_error(const std::string& code, const std::string& message, const std::string& field);
    void do_write();
    void on_write(bool was_frame, beast::error_code ec, std::size_t bytes);
    void do_close(beast::websocket::close_code code, const std::string& reason);
    void on_close(beast::error_code ec);
    void arm_timer();
    void on_timer(beast::error_code ec);
    void leave(const std::string& why);

    beast::websocket::stream<beast::tcp_stream> ws_;
    beast::flat_buffer buffer_;
    net::steady_timer timer_;
    std::shared_ptr<server_state> state_;
    std::string pond_name_, query_token_, peer_;
    std::uint64_t session_id_ = 0;
    std::uint64_t viewer_id_ = 0;
    std::shared_ptr<live_pond> pond_;
    bool joined_ = false, left_ = false, closing_ = false, writing_ = false;
    bool dead_ = false; // a read or write failed: no more writes, no more timer
    viewer_prefs prefs_;
    std::chrono::steady_clock::time_point opened_;

    std::deque<shared_msg> texts_;
    shared_msg frame_slot_;
    std::atomic<bool> slot_full_{false}; // read by the render thread
    std::uint64_t slot_frame_ = 0;
    shared_msg in_flight_;
    std::uint64_t in_flight_frame_ = 0;
    std::uint64_t last_written_frame_ = 0;
    bool ack_mode_ = false;
    std::deque<std::uint64_t> unacked_; // frames written and not yet acked (ack mode)

    token_bucket impulses_;
    std::deque<std::chrono::steady_clock::time_point> errors_;
    std::atomic<std::uint64_t> frames_dropped_{0};
    std::uint64_t frames_sent_ = 0, texts_dropped_ = 0, sent_at_last_stats_ = 0;
    std::uint64_t bytes_sent_ = 0, bytes_at_last_stats_ = 0; // WebSocket payload bytes written
    double last_rate_ = 0; // bytes a second at the last stats, in server_metrics()' gauge
    std::chrono::steady_clock::time_point last_stats_;
};

} // namespace pond
