#pragma once
/// \file
/// The one YAML reader of hoi's input files (room.yaml, pair specs, landmark files). It
/// collects every problem instead of stopping at the first, so a user fixes a file in one go;
/// each problem names the file, the line and column, and the key path:
///
///   pair.yaml:7:10: source.units: must lie in [1e-06, 1000], got 0
///
/// Readers take the node to read (which may be absent: then they return false and report
/// nothing) and the key path it stands at, and return true only when they stored a value.
/// Quoted scalars are strings even when they look like numbers ("0.5" is not 0.5).
///
/// Thread safety: none; one Reader per file being read.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/conventions.h"
#include "core/common/status.h"

namespace hoi::yaml {

class Reader {
 public:
  /// `name` starts every message: the file as the user knows it ("pair.yaml", a full path).
  explicit Reader(std::string name) : name_(std::move(name)) {}

  const std::vector<std::string>& errors() const { return errors_; }
  /// Every problem found, one per line: not_found when all are missing files, else
  /// invalid_argument; OK when there are none.
  Status status() const;
  bool only_missing_files() const { return !errors_.empty() && missing_files_ == errors_.size(); }

  /// Records a problem at `mark` (line < 0: no position) and key path `path` (may be empty).
  void error(const YAML::Mark& mark, const std::string& path, const std::string& what);
  /// As error(), counted as a missing file (status() is not_found when every problem is one).
  void missing_file(const YAML::Mark& mark, const std::string& path, const std::string& what);

  /// Checks that `node` is a map whose keys are all in `allowed` (and none repeats). False
  /// (and an error) when it is not a map; unknown or repeated keys are errors but return true,
  /// so the known keys are still read.
  bool expect_map(const YAML::Node& node, const std::string& path,
                  std::initializer_list<std::string_view> allowed);

  /// A number in [lo, hi] (inclusive).
  bool number(const YAML::Node& node, const std::string& path, double lo, double hi, double* out);
  /// A number in [lo, hi], or the word "auto" (stored as 0).
  bool number_or_auto(const YAML::Node& node, const std::string& path, double lo, double hi,
                      double* out);
  /// An integer in [lo, hi].
  bool integer(const YAML::Node& node, const std::string& path, long lo, long hi, int* out);
  /// true or false (unquoted).
  bool boolean(const YAML::Node& node, const std::string& path, bool* out);
  /// A non-empty string (any scalar).
  bool string(const YAML::Node& node, const std::string& path, std::string* out);
  /// Any scalar, the empty one included ("" may mean "off").
  bool text(const YAML::Node& node, const std::string& path, std::string* out);
  /// Three numbers [x, y, z].
  bool vec3(const YAML::Node& node, const std::string& path, Vec3* out);

  /// What a node is, for messages ("a map", "'abc'", "a list of 2").
  static std::string describe(const YAML::Node& node);
  /// "a.b" from "a" and "b"; just `key` at the top level.
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string name_;
  std::vector<std::string> errors_;
  std::size_t missing_files_ = 0;
};

/// Parses YAML text; a syntax error becomes the reader's first error, with its position, and
/// the result is that error.
Result<YAML::Node> load_yaml(Reader& r, const std::string& text);

}  // namespace hoi::yaml
