#pragma once
/// \file
/// The text of an errno value, thread-safe (std::strerror may share a static buffer).

#include <string>
#include <system_error>

namespace hoi {

inline std::string errno_text(int err) { return std::generic_category().message(err); }

}  // namespace hoi
