#pragma once
/// \file
/// UTF-8 for protobuf string fields, which must hold valid UTF-8 (a parser refuses anything
/// else, and the JSON printer fails on it) while file names and messages built from them need
/// not be.

#include <string>
#include <string_view>

namespace hoi {

/// `text` with every byte that does not begin a well-formed UTF-8 sequence (a stray
/// continuation byte, a truncated sequence, an overlong two-byte form) replaced by '?'.
std::string utf8_sanitized(std::string_view text);

}  // namespace hoi
