// Little binary writer/reader for checkpoints and cached beds.
//
// Values are written in the machine's byte order (checkpoints are for resuming on the
// same kind of machine; the header records the order). The reader never trusts a
// length it reads: every array size is checked against what is left, so a truncated or
// corrupted file gives a FormatError, never a huge allocation or a read past the end.
#pragma once

#include <polydem/error.hpp>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace polydem {

/// A file that is not the state it claims to be (truncated, damaged, another format).
class FormatError : public UserError {
 public:
  using UserError::UserError;
};

/// Whether a checksum mismatch refuses the data. Only fuzzing builds (the fuzz preset
/// defines the conventional FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION) accept it, so that
/// the fuzzer's inputs reach the structural checks behind the checksum; such a build
/// must never read real files.
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
inline constexpr bool kEnforceChecksums = false;
#else
inline constexpr bool kEnforceChecksums = true;
#endif

class ByteWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&value, sizeof(T));
  }
  template <class T>
  void putArray(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(static_cast<std::uint64_t>(values.size()));
    append(values.data(), values.size() * sizeof(T));
  }
  const std::vector<char>& bytes() const { return bytes_; }
  /// The bytes, moved out (the writer is empty after).
  std::vector<char> take() { return std::move(bytes_); }

 private:
  void append(const void* data, std::size_t size) {
    if (size == 0) return;
    const std::size_t offset = bytes_.size();
    bytes_.resize(offset + size);
    std::memcpy(bytes_.data() + offset, data, size);
  }
  std::vector<char> bytes_;
};

class ByteReader {
 public:
  ByteReader(const char* data, std::size_t size) : data_(data), size_(size) {}

  template <class T>
  T get(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, data_ + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  template <class T>
  std::vector<T> getArray(const char* what) {
    const auto count = get<std::uint64_t>(what);
    if (count > (size_ - offset_) / sizeof(T))
      throw FormatError(std::string("array '") + what + "' claims more elements than the file holds");
    std::vector<T> values(static_cast<std::size_t>(count));
    if (values.empty()) return values;  // memcpy to the null data() of an empty vector is undefined
    std::memcpy(values.data(), data_ + offset_, values.size() * sizeof(T));
    offset_ += values.size() * sizeof(T);
    return values;
  }
  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return size_ - offset_; }

 private:
  void need(std::size_t bytes, const char* what) const {
    if (bytes > size_ - offset_) throw FormatError(std::string("the data ends inside '") + what + "'");
  }
  const char* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
};

}  // namespace polydem
