#pragma once
/// \file
/// The daemon's one way of writing JSON: a protobuf message through protobuf's JSON mapping,
/// with the proto field names and every field printed (the admin RPC's replies and errors,
/// the viewer's /v1/room).

#include <google/protobuf/message.h>

#include <string>
#include <string_view>

#include "core/common/status.h"

namespace hoi::srv {

/// `message` as compact JSON. Fails only for a string field that is not UTF-8 (protobuf's
/// JSON mapping refuses it); see utf8_or_replaced.
Result<std::string> to_json(const google::protobuf::Message& message);

/// `text` with every byte that is not part of valid UTF-8 replaced by U+FFFD, so that text
/// from a client (a method name, a path) can go into a JSON string.
std::string utf8_or_replaced(std::string_view text);

}  // namespace hoi::srv
