// names.h: an enum's names as one table, read and written by one pair of
// functions (views, output formats), so that a name is spelled in one place.
#pragma once

#include <cstddef>
#include <string_view>
#include <utility>

namespace pond {

template <class E> using enum_name = std::pair<std::string_view, E>;

template <class E, std::size_t N> bool parse_name(const enum_name<E> (&names)[N], std::string_view s, E& out) {
    for (const auto& [name, e] : names)
        if (s == name) return out = e, true;
    return false;
}

template <class E, std::size_t N> std::string_view name_of(const enum_name<E> (&names)[N], E e) {
    for (const auto& [name, f] : names)
        if (e == f) return name;
    return "?";
}

} // namespace pond
