// http_session.cpp: one HTTP connection's transport: read a request, hand
// it to the handlers (handlers/handlers.h), write the answer, time out,
// drain a refused body, and upgrade /ws to a websocket_session.
#include "http_session.h"

#include "handlers/responses.h"

#include "log.h"
#include "metrics.h"
#include "session_util.h"
#include "websocket_session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

namespace pond {

std::chrono::steady_clock::duration http_session::io_timeout() const {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(state_->cfg.limits.http_timeout_s));
}

http_session::http_session(tcp::socket&& socket, std::shared_ptr<server_state> state)
    : stream_(std::move(socket)), state_(std::move(state)) {
    beast::error_code ec;
    auto ep = stream_.socket().remote_endpoint(ec);
    peer_ = ec ? "?" : ep.address().to_string() + ":" + std::to_string(ep.port());
}

http_session::~http_session() { state_->remove_session(session_id_); }

void http_session::run() {
    session_id_ = state_->add_session(weak_from_this());
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&http_session::do_read, shared_from_this()));
}

void http_session::shutdown() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
        self->stopping_ = true;
        if (!self->busy_) self->stream_.cancel(); // an idle keep-alive read ends now
    });
}

void http_session::do_read() {
    if (stopping_) return do_close();
    parser_.emplace();
    parser_->body_limit(state_->cfg.limits.rest_max_body);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(io_timeout());
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&http_session::on_read, shared_from_this()));
}

void http_session::on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) return do_close();
    if (ec == http::error::body_limit || ec == http::error::header_limit) {
        request req;
        req.version(11);
        req.keep_alive(false);
        stopping_ = true;
        busy_ = true;
        linger_ = true;
        bool body = ec == http::error::body_limit;
        return send_error(req, body ? http::status::payload_too_large : http::status::request_header_fields_too_large,
                          "too_large",
                          body ? "body: larger than the limit of " + std::to_string(state_->cfg.limits.rest_max_body) +
                                     " bytes"
                               : "headers: larger than 16 KiB",
                          body ? "body" : "headers");
    }
    if (ec) {
        if (!quiet(ec)) {
            request req;
            req.version(11);
            req.keep_alive(false);
            stopping_ = true;
            busy_ = true;
            return send_error(req, http::status::bad_request, "bad_http", "request: " + ec.message(), "");
        }
        return do_close();
    }
    busy_ = true;
    handle(parser_->release());
}

void http_session::send(response&& res) {
    server_metrics().rest_response(static_cast<int>(res.result_int()));
    res.set(http::field::server, "pond");
    if (stopping_) res.keep_alive(false);
    // HEAD (RFC 9110 9.3.2): the headers a GET would get, and no body. An
    // answer's length is its body's, unless a HEAD answer set its own (a
    // static file's, not read) or has none to give (a render not rendered).
    if (!head_ || !res.body().empty()) res.prepare_payload();
    if (head_) res.body().clear();
    res_ = std::make_shared<response>(std::move(res));
    stream_.expires_after(io_timeout());
    // A HEAD answer has no body to frame, so its connection stays open even
    // without a Content-Length (Beast's need_eof() would end it).
    bool close = head_ ? !res_->keep_alive() : res_->need_eof();
    http::async_write(stream_, *res_, beast::bind_front_handler(&http_session::on_write, shared_from_this(), close));
}

void http_session::on_write(bool close, beast::error_code ec, std::size_t) {
    busy_ = false;
    res_.reset();
    if (ec) {
        if (!quiet(ec)) log_line("http " + peer_ + ": write failed: " + ec.message());
        return;
    }
    if (close || stopping_) return do_close();
    do_read();
}

void http_session::do_close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    if (!linger_ || ec) return;
    // Closing with unread data would reset the connection and could destroy the
    // error response in flight; read what the client still sends, for a while.
    drain_.resize(64 * 1024);
    stream_.expires_after(std::chrono::seconds(2));
    stream_.async_read_some(net::buffer(drain_), beast::bind_front_handler(&http_session::on_drain, shared_from_this()));
}

void http_session::on_drain(beast::error_code ec, std::size_t) {
    if (ec) return; // eof, timeout or reset: done
    stream_.async_read_some(net::buffer(drain_), beast::bind_front_handler(&http_session::on_drain, shared_from_this()));
}

void http_session::handle(request&& req) {
    // Defence in depth: whatever a request makes throw, it gets a 500 and the
    // server keeps serving (an exception leaving an Asio handler ends the
    // network thread's run(); see also run_server).
    unsigned version = req.version();
    try {
        route(std::move(req));
    } catch (const std::exception& e) {
        log_line("error: http " + peer_ + ": internal error: " + clip_utf8(e.what(), 200));
        if (res_ || !stream_.socket().is_open()) return; // answered (or upgraded) already
        request like;
        like.version(version);
        like.keep_alive(false);
        stopping_ = true;
        send_error(like, http::status::internal_server_error, "internal_error",
                   "server: internal error while answering this request", "");
    }
}

void http_session::send_error(const request& req, http::status st, const std::string& code,
                              const std::string& message, const std::string& field) {
    send(error_response(req, st, code, message, field));
}

void http_session::route(request&& req) {
    auto self = shared_from_this();
    auto work = net::prefer(stream_.get_executor(), net::execution::outstanding_work.tracked);
    responder r{[self](response&& res) { self->send(std::move(res)); },
                [work](std::function<void()> f) { net::post(work, std::move(f)); }};
    head_ = req.method() == http::verb::head;
    if (auto grant = handle_request(handler_context{*state_, peer_}, req, r)) upgrade(std::move(req), *grant);
}

void http_session::upgrade(request&& req, const upgrade_grant& g) {
    stream_.expires_never(); // the websocket stream sets its own timeouts
    std::make_shared<websocket_session>(stream_.release_socket(), state_, g.pond, g.token, peer_)->run(std::move(req));
}

} // namespace pond
