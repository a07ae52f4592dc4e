#pragma once
/// \file
/// The room's and the admin RPC's bearer tokens: reading them, comparing them.

#include <string>
#include <string_view>

#include "core/common/status.h"

namespace hoi::srv {

/// Constant-time token comparison (the time depends on the lengths only). An empty
/// `expected` matches nothing.
bool token_equal(std::string_view given, std::string_view expected);
/// Reads a token file (the first line, trailing whitespace dropped; at least 16 characters).
Result<std::string> read_token_file(const std::string& path);

}  // namespace hoi::srv
