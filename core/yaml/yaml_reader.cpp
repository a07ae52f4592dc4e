#include "core/yaml/yaml_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

namespace hoi::yaml {

namespace {

// Quoted scalars are strings even when they look like numbers ("0.5"): yaml-cpp tags plain
// scalars "?" and quoted ones "!".
bool plain(const YAML::Node& node) { return node.Tag() != "!"; }

bool parse_number(const YAML::Node& node, double* out) {
  if (!node.IsScalar() || !plain(node) || node.Scalar().empty()) return false;
  const std::string& s = node.Scalar();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (*end != '\0' || errno != 0 || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

std::string join_names(std::initializer_list<std::string_view> names) {
  std::string out;
  for (std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

std::string format(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

Status Reader::status() const {
  if (errors_.empty()) return {};
  std::string all;
  for (const std::string& e : errors_) all += (all.empty() ? "" : "\n") + e;
  return only_missing_files() ? not_found(all) : invalid_argument(all);
}

void Reader::error(const YAML::Mark& mark, const std::string& path, const std::string& what) {
  std::string where = name_;
  if (mark.line >= 0)
    where += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  errors_.push_back(where + ": " + (path.empty() ? std::string() : path + ": ") + what);
}

void Reader::missing_file(const YAML::Mark& mark, const std::string& path,
                          const std::string& what) {
  error(mark, path, what);
  ++missing_files_;
}

bool Reader::expect_map(const YAML::Node& node, const std::string& path,
                        std::initializer_list<std::string_view> allowed) {
  if (!node.IsMap()) {
    error(node.Mark(), path,
          "expected a map of " + join_names(allowed) + ", got " + describe(node));
    return false;
  }
  std::set<std::string> seen;
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    const std::string key_path = path.empty() ? key : path + "." + key;
    if (!kv.first.IsScalar()) {
      error(kv.first.Mark(), path, "keys must be plain names");
      continue;
    }
    bool known = false;
    for (std::string_view a : allowed) known = known || a == key;
    if (!known) {
      error(kv.first.Mark(), key_path, "unknown key (expected one of " + join_names(allowed) + ")");
    } else if (!seen.insert(key).second) {
      error(kv.first.Mark(), key_path, "duplicate key");
    }
  }
  return true;
}

bool Reader::number(const YAML::Node& node, const std::string& path, double lo, double hi,
                    double* out) {
  if (!node) return false;
  double v = 0;
  if (!parse_number(node, &v)) {
    error(node.Mark(), path, "expected a number, got " + describe(node));
    return false;
  }
  if (!(v >= lo && v <= hi)) {
    error(node.Mark(), path,
          "must lie in [" + format(lo) + ", " + format(hi) + "], got " + node.Scalar());
    return false;
  }
  *out = v;
  return true;
}

bool Reader::number_or_auto(const YAML::Node& node, const std::string& path, double lo, double hi,
                            double* out) {
  if (!node) return false;
  if (node.IsScalar() && node.Scalar() == "auto") {
    *out = 0.0;
    return true;
  }
  double v = 0;
  if (!parse_number(node, &v)) {
    error(node.Mark(), path, "expected a number or \"auto\", got " + describe(node));
    return false;
  }
  return number(node, path, lo, hi, out);
}

bool Reader::integer(const YAML::Node& node, const std::string& path, long lo, long hi, int* out) {
  if (!node) return false;
  long v = 0;
  const std::string s = node.IsScalar() ? node.Scalar() : std::string();
  char* end = nullptr;
  errno = 0;
  if (node.IsScalar() && plain(node) && !s.empty()) v = std::strtol(s.c_str(), &end, 10);
  if (end == nullptr || *end != '\0' || errno != 0) {
    error(node.Mark(), path, "expected an integer, got " + describe(node));
    return false;
  }
  if (v < lo || v > hi) {
    error(node.Mark(), path,
          "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + s);
    return false;
  }
  *out = static_cast<int>(v);
  return true;
}

bool Reader::boolean(const YAML::Node& node, const std::string& path, bool* out) {
  if (!node) return false;
  if (node.IsScalar() && plain(node) && (node.Scalar() == "true" || node.Scalar() == "false")) {
    *out = node.Scalar() == "true";
    return true;
  }
  error(node.Mark(), path, "expected true or false, got " + describe(node));
  return false;
}

bool Reader::string(const YAML::Node& node, const std::string& path, std::string* out) {
  if (!node) return false;
  if (!node.IsScalar() || node.Scalar().empty()) {
    error(node.Mark(), path, "expected a non-empty string, got " + describe(node));
    return false;
  }
  *out = node.Scalar();
  return true;
}

bool Reader::text(const YAML::Node& node, const std::string& path, std::string* out) {
  if (!node) return false;
  if (!node.IsScalar()) {
    error(node.Mark(), path, "expected a string, got " + describe(node));
    return false;
  }
  *out = node.Scalar();
  return true;
}

bool Reader::vec3(const YAML::Node& node, const std::string& path, Vec3* out) {
  if (!node) return false;
  if (!node.IsSequence() || node.size() != 3) {
    error(node.Mark(), path, "expected three numbers [x, y, z], got " + describe(node));
    return false;
  }
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!parse_number(node[i], &v[static_cast<Eigen::Index>(i)])) {
      error(node[i].Mark(), path + "[" + std::to_string(i) + "]",
            "expected a number, got " + describe(node[i]));
      return false;
    }
  }
  *out = v;
  return true;
}

std::string Reader::describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size());
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      return plain(node) ? "'" + node.Scalar() + "'"
                         : "the quoted string \"" + node.Scalar() + "\"";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

Result<YAML::Node> load_yaml(Reader& r, const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    r.error(e.mark, "", "not valid YAML: " + e.msg);
    return invalid_argument(r.errors().front());
  }
}

}  // namespace hoi::yaml
