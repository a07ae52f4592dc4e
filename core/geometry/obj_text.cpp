#include "core/geometry/obj_text.h"

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

namespace hoi::geo {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The next whitespace-separated token of `line` from `*pos`; empty at the end.
std::string_view next_token(std::string_view line, std::size_t* pos) {
  while (*pos < line.size() && is_space(line[*pos])) ++*pos;
  const std::size_t start = *pos;
  while (*pos < line.size() && !is_space(line[*pos])) ++*pos;
  return line.substr(start, *pos - start);
}

}  // namespace

Result<TriMesh> parse_obj(std::string_view text, std::string_view name) {
  TriMesh mesh;
  std::size_t line_no = 0, at = 0;
  std::vector<std::int32_t> face;
  while (at <= text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view line = text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    auto where = [&] { return std::string(name) + ":" + std::to_string(line_no) + ": "; };
    std::size_t pos = 0;
    const std::string_view key = next_token(line, &pos);
    if (key == "v") {
      Vec3 v;
      for (int k = 0; k < 3; ++k) {
        const std::string_view tok = next_token(line, &pos);
        // strtod on a bounded copy: from_chars for doubles is not in every libstdc++ we target.
        const std::string copy(tok);
        char* stop = nullptr;
        v[k] = copy.empty() ? NAN : std::strtod(copy.c_str(), &stop);
        if (copy.empty() || stop != copy.c_str() + copy.size() || !std::isfinite(v[k])) {
          return invalid_argument(where() + "vertex needs three finite coordinates");
        }
      }
      mesh.positions.push_back(v);
    } else if (key == "f") {
      face.clear();
      for (std::string_view tok = next_token(line, &pos); !tok.empty();
           tok = next_token(line, &pos)) {
        const std::string_view index_text = tok.substr(0, tok.find('/'));
        long index = 0;
        const auto [ptr, ec] =
            std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
        if (ec != std::errc() || ptr != index_text.data() + index_text.size() ||
            index_text.empty()) {
          return invalid_argument(where() + "bad face index '" + std::string(tok) + "'");
        }
        const long n = static_cast<long>(mesh.positions.size());
        const long v =
            index > 0 ? index - 1 : n + index;  // negative: relative to the vertices so far
        if (index == 0 || v < 0 || v >= n) {
          return invalid_argument(where() + "face index " + std::string(index_text) +
                                  " out of range");
        }
        face.push_back(static_cast<std::int32_t>(v));
      }
      if (face.size() < 3) return invalid_argument(where() + "a face needs three or more vertices");
      for (std::size_t k = 1; k + 1 < face.size(); ++k)
        mesh.triangles.push_back({face[0], face[k], face[k + 1]});
    }
    if (end == text.size()) break;
  }
  return mesh;
}

}  // namespace hoi::geo
