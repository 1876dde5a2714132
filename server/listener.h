// listener.h: accepts TCP connections and starts an http_session on its own
// strand for each; stop() closes the acceptor (SIGTERM: stop accepting).
#pragma once

#include "server_state.h"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>

#include <memory>

namespace pond {

namespace net = boost::asio;
using tcp = net::ip::tcp;

class listener : public std::enable_shared_from_this<listener> {
  public:
    // Throws boost::system::system_error naming what failed (open, bind, listen).
    listener(net::io_context& ioc, const tcp::endpoint& ep, std::shared_ptr<server_state> state);
    tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }
    void run();
    void stop();

  private:
    void do_accept();
    void on_accept(boost::system::error_code ec, tcp::socket socket);

    net::io_context& ioc_;
    tcp::acceptor acceptor_;
    std::shared_ptr<server_state> state_;
};

} // namespace pond
