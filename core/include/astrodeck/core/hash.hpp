// FNV-1a, 64 bit (Fowler, Noll, Vo): a fast non-cryptographic hash for cache keys and file
// fingerprints (the identification database cache, the catalog tool's source files). Not for
// security: anyone can construct collisions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace astrodeck {

class Fnv1a64 {
 public:
  static constexpr std::uint64_t kOffsetBasis = 0xcbf29ce484222325ULL;
  static constexpr std::uint64_t kPrime = 0x100000001b3ULL;

  void Add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= kPrime;
    }
  }
  // The object representation of a trivially copyable value (so: byte order of this host).
  template <typename T>
  void AddValue(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    Add(&value, sizeof value);
  }
  std::uint64_t value() const { return hash_; }

  static std::uint64_t Of(std::string_view bytes) {
    Fnv1a64 hash;
    hash.Add(bytes.data(), bytes.size());
    return hash.value();
  }

 private:
  std::uint64_t hash_ = kOffsetBasis;
};

}  // namespace astrodeck
