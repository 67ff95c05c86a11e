// Binary blobs for checkpoints: little-endian PODs and vectors appended to a byte buffer, read
// back with bounds checks (a truncated blob throws InputError instead of reading garbage).
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"

namespace drumsim {

class BlobWriter {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename T, typename A>
  void put_vector(const std::vector<T, A>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
    bytes_.insert(bytes_.end(), p, p + v.size() * sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

class BlobReader {
 public:
  BlobReader(const std::uint8_t* data, std::size_t size, std::string what)
      : data_(data), size_(size), what_(std::move(what)) {}
  template <typename T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T, typename A>
  void get_vector(std::vector<T, A>& v) {
    const auto n = get<std::uint64_t>();
    if (n > (size_ - pos_) / sizeof(T)) fail();
    v.resize(n);
    if (n) std::memcpy(v.data(), data_ + pos_, n * sizeof(T));  // data() may be null when empty
    pos_ += n * sizeof(T);
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  bool at_end() const { return pos_ == size_; }

 private:
  void need(std::size_t n) {
    if (n > size_ - pos_) fail();
  }
  [[noreturn]] void fail() const { throw InputError(what_ + ": truncated or corrupted data"); }
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  std::string what_;
};

// FNV-1a, 64 bit: the checkpoint checksum.
inline std::uint64_t fnv1a(const std::uint8_t* p, std::size_t n,
                           std::uint64_t h = 1469598103934665603ull) {
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

}  // namespace drumsim
