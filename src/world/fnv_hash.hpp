// 64-bit FNV-1a: the state hash of determinism tests and the checksum of checkpoints.
// Not cryptographic; it only has to change when any bit of the input does.
#pragma once

#include <cstddef>
#include <cstdint>

namespace polydem {

class Fnv1a {
 public:
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      hash_ ^= p[i];
      hash_ *= 0x100000001b3ULL;
    }
  }
  template <class T>
  void add(const T& value) {
    add(&value, sizeof(T));
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

}  // namespace polydem
