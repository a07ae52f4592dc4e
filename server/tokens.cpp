#include "server/tokens.h"

#include <openssl/crypto.h>

#include <cctype>
#include <fstream>

namespace hoi::srv {

bool token_equal(std::string_view given, std::string_view expected) {
  if (expected.empty() || given.size() != expected.size()) return false;
  return CRYPTO_memcmp(given.data(), expected.data(), expected.size()) == 0;
}

Result<std::string> read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return not_found("token file " + path + " does not exist or cannot be read");
  std::string token;
  std::getline(in, token);
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  if (token.size() < 16)
    return invalid_argument("the token in " + path + " is shorter than 16 characters");
  return token;
}

}  // namespace hoi::srv
