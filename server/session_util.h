// session_util.h: what the HTTP and the WebSocket session both need: which
// network errors are the ordinary end of a connection (not worth a log
// line), and a token comparison that takes the same time wherever it differs.
#pragma once

#include <boost/beast/core/error.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/websocket/error.hpp>
#include <boost/asio/error.hpp>

#include <string>
#include <string_view>

namespace pond {

// A peer that went away, a cancelled operation, a timeout: the ordinary end.
inline bool quiet(const boost::beast::error_code& ec) {
    namespace net = boost::asio;
    namespace beast = boost::beast;
    return ec == net::error::operation_aborted || ec == beast::error::timeout || ec == net::error::eof ||
           ec == net::error::connection_reset || ec == net::error::broken_pipe ||
           ec == beast::http::error::end_of_stream || ec == beast::websocket::error::closed;
}

// Constant time in the position of the first difference (the length may show).
inline bool token_ok(const std::string& want, std::string_view got) {
    if (want.size() != got.size()) return false;
    unsigned char d = 0;
    for (std::size_t i = 0; i < want.size(); ++i) d |= static_cast<unsigned char>(want[i] ^ got[i]);
    return d == 0;
}

} // namespace pond
