#include "core/common/utf8.h"

#include <gtest/gtest.h>

#include <string>

namespace hoi {
namespace {

TEST(Utf8Sanitized, KeepsValidUtf8) {
  const std::string text =
      "chair \xc3\xa9t\xc3\xa9 \xe2\x86\x92 \xf0\x9f\xaa\x91";  // é, →, a 4-byte emoji
  EXPECT_EQ(utf8_sanitized(text), text);
  EXPECT_EQ(utf8_sanitized(""), "");
}

TEST(Utf8Sanitized, ReplacesEachInvalidByte) {
  EXPECT_EQ(utf8_sanitized("a\xff"
                           "b"),
            "a?b");                                          // never valid
  EXPECT_EQ(utf8_sanitized("\x80x"), "?x");                  // stray continuation byte
  EXPECT_EQ(utf8_sanitized("caf\xc3"), "caf?");              // truncated at the end
  EXPECT_EQ(utf8_sanitized("\xe2\x86z"), "??z");             // truncated in the middle
  EXPECT_EQ(utf8_sanitized("\xc0\xaf"), "??");               // overlong '/'
  EXPECT_EQ(utf8_sanitized("lat\xe9n1.obj"), "lat?n1.obj");  // Latin-1 file name
}

}  // namespace
}  // namespace hoi
