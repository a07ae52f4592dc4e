#include "core/body/bvh.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

namespace hoi::body {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Tokenizer that tracks line numbers for error messages.
class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}
  bool next(std::string_view* tok) {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= text_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    *tok = text_.substr(start, pos_ - start);
    return true;
  }
  bool number(double* v) {
    std::string_view tok;
    if (!next(&tok)) return false;
    std::string s(tok);
    char* end = nullptr;
    *v = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(*v);
  }
  int line() const { return line_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

Status error_at(const Lexer& lx, const std::string& what) {
  return invalid_argument("BVH line " + std::to_string(lx.line()) + ": " + what);
}

int axis_of(Channel c) { return static_cast<int>(c) % 3; }
bool is_rotation(Channel c) { return c >= Channel::kXrot; }

}  // namespace

Eigen::Quaterniond rotation_from_channels(const std::vector<Channel>& channels,
                                          const double* values) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  int k = 0;
  for (Channel c : channels) {
    if (is_rotation(c)) {
      q = q * Eigen::Quaterniond(
                  Eigen::AngleAxisd(values[k] * kDeg, Eigen::Vector3d::Unit(axis_of(c))));
    }
    ++k;
  }
  return q.normalized();
}

Result<Motion> parse_bvh(std::string_view text, double scale) {
  if (!(scale > 0) || !std::isfinite(scale))
    return invalid_argument("metres_per_unit must be positive");
  Lexer lx(text);
  std::string_view tok;
  if (!lx.next(&tok) || tok != "HIERARCHY") return error_at(lx, "expected HIERARCHY");
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> offsets;
  std::vector<bool> end_sites;
  std::vector<std::vector<Channel>> channels;
  std::vector<int> stack;
  int total_channels = 0;
  bool expect_joint = true;
  while (lx.next(&tok)) {
    if (tok == "MOTION") break;
    if (tok == "ROOT" || tok == "JOINT" || tok == "End") {
      const bool end = tok == "End";
      if ((tok == "ROOT") != stack.empty() && !end)
        return error_at(lx, "ROOT must come first and only once");
      if (end && stack.empty()) return error_at(lx, "End Site outside a joint");
      std::string name;
      if (end) {
        if (!lx.next(&tok) || tok != "Site") return error_at(lx, "expected 'Site' after 'End'");
        name = names[static_cast<std::size_t>(stack.back())] + "_end";
      } else {
        if (!lx.next(&tok)) return error_at(lx, "joint without a name");
        name = std::string(tok);
      }
      if (!lx.next(&tok) || tok != "{") return error_at(lx, "expected '{'");
      if (!lx.next(&tok) || tok != "OFFSET") return error_at(lx, "expected OFFSET");
      Vec3 o;
      for (int k = 0; k < 3; ++k) {
        if (!lx.number(&o[k])) return error_at(lx, "OFFSET needs three finite numbers");
      }
      std::vector<Channel> ch;
      if (!end) {
        if (!lx.next(&tok) || tok != "CHANNELS") return error_at(lx, "expected CHANNELS");
        double n = 0;
        if (!lx.number(&n) || n < 0 || n > 6 || n != std::floor(n))
          return error_at(lx, "CHANNELS count must be 0..6");
        for (int k = 0; k < static_cast<int>(n); ++k) {
          if (!lx.next(&tok)) return error_at(lx, "missing channel name");
          static constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                                        "Xrotation", "Yrotation", "Zrotation"};
          int found = -1;
          for (int c = 0; c < 6; ++c) {
            if (tok == kNames[c]) found = c;
          }
          if (found < 0) return error_at(lx, "unknown channel '" + std::string(tok) + "'");
          // Each channel at most once per joint (so at most three rotations: the writer and
          // the Euler decomposition rely on it; found by fuzz_bvh).
          for (Channel prev : ch) {
            if (prev == static_cast<Channel>(found))
              return error_at(lx, "channel '" + std::string(tok) + "' repeated");
          }
          ch.push_back(static_cast<Channel>(found));
        }
        total_channels += static_cast<int>(n);
      }
      names.push_back(name);
      parents.push_back(stack.empty() ? -1 : stack.back());
      offsets.push_back(o * scale);
      end_sites.push_back(end);
      channels.push_back(std::move(ch));
      stack.push_back(static_cast<int>(names.size()) - 1);
      if (names.size() > 10000) return error_at(lx, "more than 10000 joints");
      expect_joint = false;
    } else if (tok == "}") {
      if (stack.empty()) return error_at(lx, "unbalanced '}'");
      stack.pop_back();
    } else {
      return error_at(lx, "unexpected '" + std::string(tok) + "'");
    }
  }
  if (expect_joint || names.empty()) return error_at(lx, "no joints");
  if (!stack.empty()) return error_at(lx, "unbalanced '{' in HIERARCHY");
  if (tok != "MOTION") return error_at(lx, "expected MOTION");
  auto skeleton = Skeleton::create(names, parents, offsets, end_sites);
  if (!skeleton.ok()) return skeleton.status();
  double frames = 0;
  if (!lx.next(&tok) || tok != "Frames:" || !lx.number(&frames) || frames < 0 ||
      frames != std::floor(frames) || frames > 1e7) {
    return error_at(lx, "expected 'Frames: N'");
  }
  if (!lx.next(&tok) || tok != "Frame" || !lx.next(&tok) || tok != "Time:")
    return error_at(lx, "expected 'Frame Time:'");
  Motion m;
  if (!lx.number(&m.frame_time_s) || !(m.frame_time_s > 0))
    return error_at(lx, "Frame Time must be positive");
  m.skeleton = std::move(skeleton).value();
  m.channels = std::move(channels);
  const int n = m.skeleton.num_joints();
  std::vector<double> values(static_cast<std::size_t>(total_channels));
  m.frames.reserve(static_cast<std::size_t>(frames));
  for (long f = 0; f < static_cast<long>(frames); ++f) {
    for (double& v : values) {
      if (!lx.number(&v))
        return error_at(lx, "frame " + std::to_string(f) + " has too few finite values");
    }
    Pose pose = Pose::rest(m.skeleton);
    std::size_t k = 0;
    for (int j = 0; j < n; ++j) {
      const auto& ch = m.channels[static_cast<std::size_t>(j)];
      Vec3 translation = m.skeleton.offset(j);
      bool has_position = false;
      for (std::size_t c = 0; c < ch.size(); ++c) {
        if (!is_rotation(ch[c])) {
          if (!has_position) translation = Vec3::Zero();
          has_position = true;
          translation[axis_of(ch[c])] = values[k + c] * scale;
        }
      }
      pose.local_rotations[static_cast<std::size_t>(j)] =
          rotation_from_channels(ch, values.data() + k);
      if (j == 0) pose.root_position = translation;
      k += ch.size();
    }
    m.frames.push_back(std::move(pose));
  }
  return m;
}

Result<Motion> read_bvh(const std::string& path, double scale) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found("cannot open BVH file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  auto m = parse_bvh(ss.str(), scale);
  if (!m.ok()) return m.status().with_context(path);
  return m;
}

namespace {

// Euler angles (radians) for r = R_a(x) R_b(y) R_c(z) in channel order, choosing between the
// two Tait–Bryan solutions (and 2π wraps) the one closest to `previous`.
Eigen::Vector3d euler_closest(const Eigen::Quaterniond& q, const std::array<int, 3>& axes,
                              const Eigen::Vector3d& previous) {
  const Eigen::Vector3d e = q.toRotationMatrix().eulerAngles(axes[0], axes[1], axes[2]);
  const Eigen::Vector3d alt(e[0] + std::numbers::pi, std::numbers::pi - e[1],
                            e[2] + std::numbers::pi);
  auto wrap_near = [](double a, double ref) {
    return a + 2.0 * std::numbers::pi * std::round((ref - a) / (2.0 * std::numbers::pi));
  };
  Eigen::Vector3d best = e;
  double best_d = 1e300;
  for (const Eigen::Vector3d& cand : {e, alt}) {
    Eigen::Vector3d w;
    for (int k = 0; k < 3; ++k) w[k] = wrap_near(cand[k], previous[k]);
    const double d = (w - previous).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = w;
    }
  }
  return best;
}

void write_joint(std::ostringstream& out, const Motion& m, int j, int depth, double inv) {
  const std::string indent(static_cast<std::size_t>(depth) * 2, ' ');
  const Skeleton& s = m.skeleton;
  if (s.is_end_site(j)) {
    out << indent << "End Site\n";
  } else {
    out << indent << (j == 0 ? "ROOT " : "JOINT ") << s.name(j) << "\n";
  }
  out << indent << "{\n";
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s  OFFSET %.9g %.9g %.9g\n", indent.c_str(),
                s.offset(j).x() * inv, s.offset(j).y() * inv, s.offset(j).z() * inv);
  out << buf;
  if (!s.is_end_site(j)) {
    static constexpr const char* kNames[] = {"Xposition", "Yposition", "Zposition",
                                             "Xrotation", "Yrotation", "Zrotation"};
    const auto& ch = m.channels[static_cast<std::size_t>(j)];
    out << indent << "  CHANNELS " << ch.size();
    for (Channel c : ch) out << " " << kNames[static_cast<int>(c)];
    out << "\n";
  }
  for (int c : s.children(j)) write_joint(out, m, c, depth + 1, inv);
  out << indent << "}\n";
}

}  // namespace

std::string format_bvh(const Motion& m, double scale) {
  const double inv = 1.0 / scale;
  std::ostringstream out;
  out << "HIERARCHY\n";
  write_joint(out, m, 0, 0, inv);
  out << "MOTION\nFrames: " << m.frames.size() << "\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "Frame Time: %.9g\n", m.frame_time_s);
  out << buf;
  const int n = m.skeleton.num_joints();
  // The hierarchy is written depth first; frame values must follow the same order.
  std::vector<int> order;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    order.push_back(j);
    const auto& ch = m.skeleton.children(j);
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
  }
  std::vector<Eigen::Vector3d> previous(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  for (const Pose& pose : m.frames) {
    bool first = true;
    for (int j : order) {
      const auto& ch = m.channels[static_cast<std::size_t>(j)];
      std::array<int, 3> axes{};
      int nr = 0;
      for (Channel c : ch) {
        if (is_rotation(c) && nr < 3) axes[static_cast<std::size_t>(nr++)] = axis_of(c);
      }
      Eigen::Vector3d euler = Eigen::Vector3d::Zero();
      if (nr == 3) {
        euler = euler_closest(pose.local_rotations[static_cast<std::size_t>(j)], axes,
                              previous[static_cast<std::size_t>(j)]);
        previous[static_cast<std::size_t>(j)] = euler;
      }
      const Vec3 t = j == 0 ? pose.root_position : m.skeleton.offset(j);
      int r = 0;
      for (Channel c : ch) {
        const double v = is_rotation(c) ? (nr == 3 ? euler[r++] / kDeg : 0.0) : t[axis_of(c)] * inv;
        std::snprintf(buf, sizeof buf, first ? "%.9g" : " %.9g", v);
        out << buf;
        first = false;
      }
    }
    out << "\n";
  }
  return out.str();
}

Status write_bvh(const std::string& path, const Motion& m, double scale) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return Status(StatusCode::kUnavailable, "cannot write " + path);
  out << format_bvh(m, scale);
  if (!out) return Status(StatusCode::kUnavailable, "cannot write " + path);
  return {};
}

double guess_metres_per_unit(const Skeleton& s) {
  // Height of the rest skeleton: the vertical extent of joint positions.
  Pose rest = Pose::rest(s);
  rest.root_position = Vec3::Zero();
  FkState fk;
  fk.resize(s.num_joints());
  forward_kinematics(s, rest, &fk);
  double lo = 1e300, hi = -1e300;
  for (const Vec3& p : fk.positions) {
    lo = std::min(lo, p.y());
    hi = std::max(hi, p.y());
  }
  const double h = hi - lo;  // ~1.5-1.9 for a person in metres (toes to head)
  if (!(h > 0)) return 1.0;
  // Candidates: metres, CMU units (1/0.45 inch), inches, decimetres, centimetres, millimetres.
  const double candidates[] = {1.0, 0.056444, 0.0254, 0.1, 0.01, 0.001};
  double best = 1.0, best_err = 1e300;
  for (double c : candidates) {
    const double err = std::abs(std::log(h * c / 1.65));
    if (err < best_err) {
      best_err = err;
      best = c;
    }
  }
  return best;
}

std::vector<std::vector<Channel>> zxy_channels(const Skeleton& skeleton) {
  std::vector<std::vector<Channel>> out;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    std::vector<Channel> ch;
    if (j == 0) ch = {Channel::kXpos, Channel::kYpos, Channel::kZpos};
    ch.insert(ch.end(), {Channel::kZrot, Channel::kXrot, Channel::kYrot});
    out.push_back(std::move(ch));
  }
  return out;
}

}  // namespace hoi::body
