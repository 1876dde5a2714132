// http_session.h: one HTTP connection, as transport only: it reads one
// request at a time (with the body and header limits and a timeout), hands
// it to handle_request (handlers/handlers.h: the REST API, health, metrics,
// static files), writes the answer when it comes (a render's comes later,
// from the render thread, through the responder), and upgrades /ws to a
// websocket_session on the same port.
#pragma once

#include "handlers/handlers.h"
#include "server_state.h"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <memory>
#include <optional>
#include <string>

namespace pond {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class http_session : public session_base, public std::enable_shared_from_this<http_session> {
  public:
    using request = beast::http::request<beast::http::string_body>;
    using response = beast::http::response<beast::http::string_body>;

    http_session(tcp::socket&& socket, std::shared_ptr<server_state> state);
    ~http_session() override;
    void run();
    void shutdown() override;

  private:
    std::chrono::steady_clock::duration io_timeout() const; // limits.http_timeout_s
    void do_read();
    void on_read(beast::error_code ec, std::size_t bytes);
    void handle(request&& req); // route() with a catch-all: 500, the server keeps serving
    void route(request&& req);
    void upgrade(request&& req, const upgrade_grant& g);
    void send(response&& res);
    void on_write(bool close, beast::error_code ec, std::size_t bytes);
    void do_close();
    void on_drain(beast::error_code ec, std::size_t bytes);

    void send_error(const request& req, beast::http::status st, const std::string& code,
                    const std::string& message, const std::string& field);

    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    std::optional<beast::http::request_parser<beast::http::string_body>> parser_;
    std::shared_ptr<server_state> state_;
    std::shared_ptr<response> res_;
    std::string peer_;
    std::uint64_t session_id_ = 0;
    bool busy_ = false;      // a request is being answered
    bool stopping_ = false;  // close after the current response
    bool linger_ = false;    // a refused body: read and drop what the client still sends
    bool head_ = false;      // the request being answered is a HEAD
    std::string drain_;
};

} // namespace pond
