#pragma once
/// \file
/// HOI_CHECK: always-on invariant checks for bugs (never for bad user input, which gets a
/// Status). A failed check prints file, line, the condition and a message to stderr, then
/// aborts, in every build type.

namespace hoi::detail {
[[noreturn]] void check_failed(const char* file, int line, const char* condition,
                               const char* message);
}  // namespace hoi::detail

#define HOI_CHECK(cond)                                           \
  do {                                                            \
    if (!(cond)) [[unlikely]]                                     \
      ::hoi::detail::check_failed(__FILE__, __LINE__, #cond, ""); \
  } while (false)

#define HOI_CHECK_MSG(cond, msg)                                     \
  do {                                                               \
    if (!(cond)) [[unlikely]]                                        \
      ::hoi::detail::check_failed(__FILE__, __LINE__, #cond, (msg)); \
  } while (false)
