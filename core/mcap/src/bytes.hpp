#pragma once
// Little-endian encoding of MCAP's fields: Out appends to a buffer, In reads from a bounded
// span and throws Truncated when a field runs past its end (a record shorter than its fields).
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "fusion/mcap/records.hpp"

namespace fusion::mcap {

struct Truncated : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Out {
  std::string& b;
  template <class T>
  void u(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      b.push_back(static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xFF));
  }
  void str(const std::string& s) {
    u(static_cast<uint32_t>(s.size()));
    b.append(s);
  }
  void map(const KeyValues& m) {
    std::string body;
    Out o{body};
    for (const auto& [k, v] : m) {
      o.str(k);
      o.str(v);
    }
    str(body);
  }
};

struct In {
  const uint8_t* p;
  std::size_t n;
  std::size_t at = 0;
  std::size_t left() const { return n - at; }
  void need(std::size_t k, const char* what) const {
    if (k > left())
      throw Truncated(std::string(what) + " needs " + std::to_string(k) + " bytes, " +
                      std::to_string(left()) + " left");
  }
  template <class T>
  T u(const char* what = "a field") {
    need(sizeof(T), what);
    uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<uint64_t>(p[at + i]) << (8 * i);
    at += sizeof(T);
    return static_cast<T>(v);
  }
  std::string bytes(std::size_t k, const char* what) {
    need(k, what);
    std::string s(reinterpret_cast<const char*>(p + at), k);
    at += k;
    return s;
  }
  std::string str(const char* what = "a string") { return bytes(u<uint32_t>(what), what); }
  KeyValues map(const char* what = "a map") {
    const uint32_t len = u<uint32_t>(what);
    need(len, what);
    In m{p + at, len};
    at += len;
    KeyValues out;
    while (m.left() > 0) {
      std::string k = m.str(what);
      out[k] = m.str(what);
    }
    return out;
  }
};

}  // namespace fusion::mcap
