// listener.cpp: see listener.h.
#include "listener.h"

#include "http_session.h"
#include "log.h"

#include <boost/asio/dispatch.hpp>

namespace pond {

listener::listener(net::io_context& ioc, const tcp::endpoint& ep, std::shared_ptr<server_state> state)
    : ioc_(ioc), acceptor_(net::make_strand(ioc)), state_(std::move(state)) {
    acceptor_.open(ep.protocol());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind(ep);
    acceptor_.listen(net::socket_base::max_listen_connections);
}

void listener::run() {
    net::dispatch(acceptor_.get_executor(), [self = shared_from_this()] { self->do_accept(); });
}

void listener::stop() {
    net::dispatch(acceptor_.get_executor(), [self = shared_from_this()] {
        boost::system::error_code ec;
        self->acceptor_.close(ec);
    });
}

void listener::do_accept() {
    acceptor_.async_accept(net::make_strand(ioc_),
                           [self = shared_from_this()](boost::system::error_code ec, tcp::socket s) {
                               self->on_accept(ec, std::move(s));
                           });
}

void listener::on_accept(boost::system::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (ec) {
        log_line("accept failed: " + ec.message());
    } else {
        socket.set_option(tcp::no_delay(true), ec); // frames and replies go out at once
        std::make_shared<http_session>(std::move(socket), state_)->run();
    }
    do_accept();
}

} // namespace pond
