#pragma once
/// \file
/// SHA-256 digests (OpenSSL's libcrypto): content hashes of meshes and map files, and the
/// .hoimap payload checksum.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace hoi {

using Sha256Digest = std::array<std::uint8_t, 32>;

/// Incremental hasher; feed bytes with update(), read the digest once with finish().
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(const void* data, std::size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  Sha256Digest finish();

 private:
  void* ctx_;  // EVP_MD_CTX*, kept opaque so callers need no OpenSSL headers
};

Sha256Digest sha256(std::string_view bytes);

/// Lowercase hex, 64 characters.
std::string to_hex(const Sha256Digest& digest);

}  // namespace hoi
