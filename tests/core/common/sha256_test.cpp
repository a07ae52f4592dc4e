#include "core/common/sha256.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace hoi {
namespace {

// FIPS 180-2 / NIST test vectors.
TEST(Sha256, KnownVectors) {
  EXPECT_EQ(to_hex(sha256("")), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(to_hex(sha256("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(to_hex(sha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(to_hex(sha256(std::string(1000000, 'a'))),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, DigestBytesOfAbc) {
  const Sha256Digest d = sha256("abc");
  EXPECT_EQ(d[0], 0xba);
  EXPECT_EQ(d[1], 0x78);
  EXPECT_EQ(d[31], 0xad);
}

TEST(Sha256, EmbeddedNulBytesAreHashed) {
  const std::string with_nul("a\0b", 3);
  EXPECT_NE(sha256(with_nul), sha256("a"));
  EXPECT_NE(sha256(with_nul), sha256("ab"));
  EXPECT_NE(sha256(std::string(1, '\0')), sha256(""));
}

TEST(Sha256, IncrementalEqualsOneShotForEverySplit) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string data(300, '\0');
  for (char& c : data) c = static_cast<char>(byte(rng));
  const Sha256Digest whole = sha256(data);
  for (std::size_t split = 0; split <= data.size(); ++split) {
    Sha256 h;
    h.update(data.data(), split);
    h.update(std::string_view(data).substr(split));
    ASSERT_EQ(h.finish(), whole) << "split at " << split;
  }
  // Many small pieces, including empty ones.
  Sha256 h;
  std::uniform_int_distribution<std::size_t> piece(0, 7);
  std::size_t pos = 0;
  while (pos < data.size()) {
    const std::size_t n = std::min(piece(rng), data.size() - pos);
    h.update(data.data() + pos, n);
    pos += n;
  }
  EXPECT_EQ(h.finish(), whole);
}

TEST(Sha256, SingleBitChangesDigest) {
  std::string data = "the quick brown fox";
  const Sha256Digest base = sha256(data);
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string flipped = data;
      flipped[i] = static_cast<char>(flipped[i] ^ (1 << bit));
      EXPECT_NE(sha256(flipped), base) << i << ":" << bit;
    }
  }
}

TEST(ToHex, LowercaseSixtyFourCharacters) {
  Sha256Digest d{};
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint8_t>(i * 8 + 7);
  const std::string hex = to_hex(d);
  ASSERT_EQ(hex.size(), 64u);
  EXPECT_EQ(hex.substr(0, 8), "070f171f");
  EXPECT_EQ(hex.substr(56), "e7eff7ff");
  Sha256Digest zeros{};
  EXPECT_EQ(to_hex(zeros), std::string(64, '0'));
  Sha256Digest ones;
  ones.fill(0xff);
  EXPECT_EQ(to_hex(ones), std::string(64, 'f'));
}

TEST(ToHex, RoundTripsEveryByteValue) {
  for (int v = 0; v < 256; ++v) {
    Sha256Digest d{};
    d[5] = static_cast<std::uint8_t>(v);
    const std::string hex = to_hex(d);
    for (char c : hex) ASSERT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')) << hex;
    EXPECT_EQ(std::stoi(hex.substr(10, 2), nullptr, 16), v);
  }
}

}  // namespace
}  // namespace hoi
