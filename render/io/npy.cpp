// npy.cpp: NumPy .npy files (format 1.0/2.0), float32 out; float32 or float64
// square 2D arrays in. The reader trusts nothing: every length is checked.
#include "image.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <unistd.h>

namespace pond {

std::string encode_npy(const field& f) {
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                         std::to_string(f.n) + ", " + std::to_string(f.n) + "), }";
    // Pad so that magic + version + length + header is a multiple of 64, ending in '\n'.
    std::size_t total = 10 + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header += '\n';
    std::string out("\x93NUMPY\x01\x00", 8);
    out += static_cast<char>(header.size() & 0xff);
    out += static_cast<char>(header.size() >> 8);
    out += header;
    std::size_t bytes = f.size() * sizeof(float);
    std::size_t at = out.size();
    out.resize(at + bytes);
    std::memcpy(out.data() + at, f.v.data(), bytes); // x86-64 and arm64 are little-endian
    return out;
}

namespace {
std::string_view value_of(std::string_view dict, std::string_view key) {
    std::string quoted = "'" + std::string(key) + "'";
    auto k = dict.find(quoted);
    if (k == std::string_view::npos) throw io_error("npy: header has no " + quoted);
    auto colon = dict.find(':', k + quoted.size());
    if (colon == std::string_view::npos) throw io_error("npy: malformed header");
    std::string_view rest = dict.substr(colon + 1);
    while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
    return rest;
}
} // namespace

field decode_npy(std::string_view b) {
    if (b.size() < 10 || b.substr(0, 6) != std::string_view("\x93NUMPY", 6))
        throw io_error("npy: not a .npy file");
    int major = static_cast<unsigned char>(b[6]);
    std::size_t hlen, hstart;
    if (major == 1) {
        hlen = static_cast<unsigned char>(b[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(b[9])) << 8);
        hstart = 10;
    } else if (major == 2 || major == 3) {
        if (b.size() < 12) throw io_error("npy: truncated header");
        hlen = 0;
        for (int k = 0; k < 4; ++k) hlen |= static_cast<std::size_t>(static_cast<unsigned char>(b[8 + k])) << (8 * k);
        hstart = 12;
    } else {
        throw io_error("npy: unsupported format version " + std::to_string(major));
    }
    if (hlen > 65536 || hstart + hlen > b.size()) throw io_error("npy: truncated header");
    std::string_view dict = b.substr(hstart, hlen);
    std::string_view descr = value_of(dict, "descr");
    std::size_t elem;
    bool f8;
    if (descr.substr(0, 5) == "'<f4'") elem = 4, f8 = false;
    else if (descr.substr(0, 5) == "'<f8'") elem = 8, f8 = true;
    else throw io_error("npy: dtype must be <f4 or <f8");
    if (value_of(dict, "fortran_order").substr(0, 5) != "False")
        throw io_error("npy: fortran_order arrays are not supported");
    std::string_view shape = value_of(dict, "shape");
    if (shape.empty() || shape.front() != '(') throw io_error("npy: malformed shape");
    auto close = shape.find(')');
    if (close == std::string_view::npos) throw io_error("npy: malformed shape");
    std::string dims(shape.substr(1, close - 1));
    long long d[3] = {0, 0, 0};
    int nd = 0;
    const char* p = dims.c_str();
    while (*p) {
        while (*p == ' ' || *p == ',') ++p;
        if (!*p) break;
        if (*p < '0' || *p > '9' || nd == 3) throw io_error("npy: malformed shape");
        errno = 0;
        char* end;
        long long v = std::strtoll(p, &end, 10);
        if (errno || v > 1'000'000) throw io_error("npy: dimension too large");
        d[nd++] = v;
        p = end;
    }
    if (nd != 2 || d[0] != d[1] || d[0] < 1)
        throw io_error("npy: must be a square 2D array (N, N)");
    if (d[0] > 4096) throw io_error("npy: N must be at most 4096");
    const int n = static_cast<int>(d[0]);
    std::size_t count = static_cast<std::size_t>(n) * n;
    std::size_t data_at = hstart + hlen;
    if (b.size() - data_at < count * elem) throw io_error("npy: truncated data");
    field f(n);
    if (!f8) std::memcpy(f.v.data(), b.data() + data_at, count * 4);
    else
        for (std::size_t k = 0; k < count; ++k) {
            double x;
            std::memcpy(&x, b.data() + data_at + 8 * k, 8);
            f.v[k] = static_cast<float>(x);
        }
    return f;
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
    std::string tmp = path + ".tmp." + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw io_error("cannot write " + path + ": " + std::strerror(errno));
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        if (!out.flush()) {
            std::remove(tmp.c_str());
            throw io_error("cannot write " + path);
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        int err = errno;
        std::remove(tmp.c_str());
        throw io_error("cannot write " + path + ": " + std::strerror(err));
    }
}

std::string read_file(const std::string& path, std::size_t max_bytes) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw io_error("cannot read " + path + ": " + std::strerror(errno));
    std::string s;
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        s.append(buf, static_cast<std::size_t>(in.gcount()));
        if (s.size() > max_bytes) throw io_error(path + ": larger than " + std::to_string(max_bytes) + " bytes");
    }
    return s;
}

} // namespace pond
