#pragma once
/// \file
/// The offline tools' one way of writing a report: a protobuf message through protobuf's JSON
/// mapping, indented, with the proto field names and every field printed, ending in a
/// newline (a text file). Used by hoi-preprocess's reports and the map's stats; the daemon's
/// compact replies are server/json_reply.h.
#include <google/protobuf/message.h>

#include <string>

namespace hoi::proto {

/// Fails only on invalid UTF-8 in a string field; callers sanitize strings (utf8_sanitized),
/// and an empty string is returned then.
std::string report_json(const google::protobuf::Message& message);

}  // namespace hoi::proto
