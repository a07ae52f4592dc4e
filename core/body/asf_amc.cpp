#include "core/body/asf_amc.h"

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

namespace hoi::body {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  std::string t;
  while (in >> t) out.push_back(t);
  return out;
}

bool to_double(const std::string& s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(*v);
}

Status asf_error(int line, const std::string& what) {
  return invalid_argument("ASF line " + std::to_string(line) + ": " + what);
}

// R = R_last ⋯ R_first for angles listed in `order` ("XYZ": x first).
Eigen::Quaterniond ordered_rotation(const double angles[3], const std::string& order, double unit) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (char c : order) {
    const int axis = c == 'X' || c == 'x' ? 0 : c == 'Y' || c == 'y' ? 1 : 2;
    q = Eigen::Quaterniond(Eigen::AngleAxisd(angles[axis] * unit, Vec3::Unit(axis))) * q;
  }
  return q;
}

struct Bone {
  std::string name;
  Vec3 direction = Vec3::Zero();
  double length = 0.0;
  double axis[3] = {0, 0, 0};
  std::string axis_order = "XYZ";
  std::vector<Channel> dofs;
};

Result<Channel> dof_channel(const std::string& s) {
  if (s == "rx" || s == "RX") return Channel::kXrot;
  if (s == "ry" || s == "RY") return Channel::kYrot;
  if (s == "rz" || s == "RZ") return Channel::kZrot;
  if (s == "tx" || s == "TX") return Channel::kXpos;
  if (s == "ty" || s == "TY") return Channel::kYpos;
  if (s == "tz" || s == "TZ") return Channel::kZpos;
  return invalid_argument("unknown dof '" + s + "'");
}

}  // namespace

Result<AsfSkeleton> parse_asf(std::string_view text, double scale) {
  if (!(scale > 0)) return invalid_argument("metres_per_unit must be positive");
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  std::string section;
  double angle_unit = std::numbers::pi / 180.0;
  Bone root;
  root.name = "root";
  std::vector<Channel> root_order;
  std::vector<Bone> bones;
  std::map<std::string, std::vector<std::string>> children;
  bool in_bone = false;
  Bone current;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    auto t = split(line);
    if (t.empty()) continue;
    if (t[0][0] == ':') {
      section = t[0];
      if (section == ":name" || section == ":version") section.clear();
      continue;
    }
    if (section == ":units") {
      if (t[0] == "angle" && t.size() > 1)
        angle_unit = (t[1] == "rad") ? 1.0 : std::numbers::pi / 180.0;
    } else if (section == ":root") {
      if (t[0] == "order") {
        for (std::size_t k = 1; k < t.size(); ++k) {
          auto c = dof_channel(t[k]);
          if (!c.ok()) return asf_error(n, c.status().message());
          root_order.push_back(*c);
        }
      } else if (t[0] == "axis" && t.size() > 1) {
        root.axis_order = t[1];
      } else if (t[0] == "orientation" && t.size() >= 4) {
        for (int k = 0; k < 3; ++k) {
          if (!to_double(t[static_cast<std::size_t>(k) + 1], &root.axis[k]))
            return asf_error(n, "bad orientation");
        }
      }
    } else if (section == ":bonedata") {
      if (t[0] == "begin") {
        if (in_bone) return asf_error(n, "nested 'begin'");
        in_bone = true;
        current = Bone{};
      } else if (t[0] == "end") {
        if (!in_bone || current.name.empty()) return asf_error(n, "'end' without a named bone");
        in_bone = false;
        bones.push_back(current);
        if (bones.size() > 1000) return asf_error(n, "more than 1000 bones");
      } else if (!in_bone) {
        return asf_error(n, "bone data outside begin/end");
      } else if (t[0] == "name" && t.size() > 1) {
        current.name = t[1];
      } else if (t[0] == "direction" && t.size() >= 4) {
        for (int k = 0; k < 3; ++k) {
          if (!to_double(t[static_cast<std::size_t>(k) + 1], &current.direction[k]))
            return asf_error(n, "bad direction");
        }
      } else if (t[0] == "length" && t.size() > 1) {
        if (!to_double(t[1], &current.length) || current.length < 0)
          return asf_error(n, "bad length");
      } else if (t[0] == "axis" && t.size() >= 5) {
        for (int k = 0; k < 3; ++k) {
          if (!to_double(t[static_cast<std::size_t>(k) + 1], &current.axis[k]))
            return asf_error(n, "bad axis");
        }
        current.axis_order = t[4];
        if (current.axis_order.size() != 3) return asf_error(n, "axis order must be three letters");
      } else if (t[0] == "dof") {
        for (std::size_t k = 1; k < t.size(); ++k) {
          auto c = dof_channel(t[k]);
          if (!c.ok()) return asf_error(n, c.status().message());
          current.dofs.push_back(*c);
        }
      }
    } else if (section == ":hierarchy") {
      if (t[0] == "begin" || t[0] == "end") continue;
      children[t[0]].assign(t.begin() + 1, t.end());
    }
  }
  if (in_bone) return asf_error(n, "unterminated bone");
  if (bones.empty()) return invalid_argument("ASF file has no bones");
  std::map<std::string, std::size_t> bone_index;
  for (std::size_t b = 0; b < bones.size(); ++b) {
    if (!bone_index.emplace(bones[b].name, b).second)
      return invalid_argument("ASF bone '" + bones[b].name + "' defined twice");
  }
  // Depth-first from the root: each bone is a joint at its start.
  AsfSkeleton out;
  out.metres_per_unit = scale;
  std::vector<std::string> names = {"root"};
  std::vector<int> parents = {-1};
  std::vector<Vec3> offsets = {Vec3::Zero()};
  std::vector<bool> end_sites = {false};
  out.dofs.push_back(root_order.empty()
                         ? std::vector<Channel>{Channel::kXpos, Channel::kYpos, Channel::kZpos,
                                                Channel::kXrot, Channel::kYrot, Channel::kZrot}
                         : root_order);
  out.axis.push_back(ordered_rotation(root.axis, root.axis_order, angle_unit));
  struct Item {
    std::string name;
    int parent_joint;
    Vec3 offset;
  };
  std::vector<Item> stack;
  auto push_children = [&](const std::string& parent, int parent_joint,
                           const Vec3& offset) -> Status {
    const auto it = children.find(parent);
    if (it == children.end()) return {};
    for (auto c = it->second.rbegin(); c != it->second.rend(); ++c) {
      if (!bone_index.count(*c))
        return invalid_argument("ASF hierarchy names unknown bone '" + *c + "'");
      stack.push_back({*c, parent_joint, offset});
    }
    return {};
  };
  HOI_RETURN_IF_ERROR(push_children("root", 0, Vec3::Zero()));
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const Bone& b = bones[bone_index[item.name]];
    const int j = static_cast<int>(names.size());
    if (j > 2000) return invalid_argument("ASF hierarchy has a cycle or is too large");
    names.push_back(b.name);
    parents.push_back(item.parent_joint);
    offsets.push_back(item.offset);
    end_sites.push_back(false);
    out.dofs.push_back(b.dofs);
    out.axis.push_back(ordered_rotation(b.axis, b.axis_order, angle_unit));
    const Vec3 vec = b.direction.normalized() * b.length * scale;
    if (!vec.allFinite()) return invalid_argument("ASF bone '" + b.name + "' has no direction");
    if (children.count(b.name) && !children[b.name].empty()) {
      HOI_RETURN_IF_ERROR(push_children(b.name, j, vec));
    } else {
      names.push_back(b.name + "_end");
      parents.push_back(j);
      offsets.push_back(vec);
      end_sites.push_back(true);
      out.dofs.emplace_back();
      out.axis.push_back(Eigen::Quaterniond::Identity());
    }
  }
  auto skeleton = Skeleton::create(names, parents, offsets, end_sites);
  if (!skeleton.ok()) return skeleton.status();
  out.skeleton = std::move(skeleton).value();
  return out;
}

Result<Motion> parse_amc(std::string_view text, const AsfSkeleton& asf, double frame_time_s) {
  std::istringstream in{std::string(text)};
  std::string line;
  int n = 0;
  Motion m;
  m.skeleton = asf.skeleton;
  m.frame_time_s = frame_time_s;
  const int nj = asf.skeleton.num_joints();
  m.channels.assign(static_cast<std::size_t>(nj), {Channel::kZrot, Channel::kXrot, Channel::kYrot});
  for (int j = 0; j < nj; ++j) {
    if (asf.skeleton.is_end_site(j)) m.channels[static_cast<std::size_t>(j)].clear();
  }
  m.channels[0] = {Channel::kXpos, Channel::kYpos, Channel::kZpos,
                   Channel::kZrot, Channel::kXrot, Channel::kYrot};
  const double deg = std::numbers::pi / 180.0;
  bool in_frame = false;
  Pose pose = Pose::rest(asf.skeleton);
  auto finish = [&]() {
    if (in_frame) m.frames.push_back(pose);
    pose = Pose::rest(asf.skeleton);
    pose.root_position = Vec3::Zero();
  };
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#' || line[0] == ':') continue;
    auto t = split(line);
    if (t.empty()) continue;
    double frame_no = 0;
    if (t.size() == 1 && to_double(t[0], &frame_no)) {
      finish();
      in_frame = true;
      continue;
    }
    if (!in_frame)
      return invalid_argument("AMC line " + std::to_string(n) +
                              ": data before the first frame number");
    const int j = asf.skeleton.find(t[0]);
    if (j < 0 || asf.skeleton.is_end_site(j)) {
      return invalid_argument("AMC line " + std::to_string(n) + ": unknown bone '" + t[0] + "'");
    }
    const auto& dofs = asf.dofs[static_cast<std::size_t>(j)];
    if (t.size() != dofs.size() + 1) {
      return invalid_argument("AMC line " + std::to_string(n) + ": bone '" + t[0] + "' needs " +
                              std::to_string(dofs.size()) + " values");
    }
    Eigen::Quaterniond mrot = Eigen::Quaterniond::Identity();
    Vec3 translation = Vec3::Zero();
    for (std::size_t k = 0; k < dofs.size(); ++k) {
      double v = 0;
      if (!to_double(t[k + 1], &v))
        return invalid_argument("AMC line " + std::to_string(n) + ": bad number '" + t[k + 1] +
                                "'");
      const int axis = static_cast<int>(dofs[k]) % 3;
      if (dofs[k] >= Channel::kXrot) {
        mrot = Eigen::Quaterniond(Eigen::AngleAxisd(v * deg, Vec3::Unit(axis))) * mrot;
      } else {
        translation[axis] = v * asf.metres_per_unit;
      }
    }
    const Eigen::Quaterniond& c = asf.axis[static_cast<std::size_t>(j)];
    pose.local_rotations[static_cast<std::size_t>(j)] = (c * mrot * c.conjugate()).normalized();
    if (j == 0) pose.root_position = translation;
  }
  finish();
  if (m.frames.empty()) return invalid_argument("AMC file has no frames");
  return m;
}

Result<Motion> read_asf_amc(const std::string& asf_path, const std::string& amc_path, double scale,
                            double frame_time_s) {
  auto slurp = [](const std::string& p, std::string* out) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return false;
    std::stringstream ss;
    ss << in.rdbuf();
    *out = ss.str();
    return true;
  };
  std::string asf_text, amc_text;
  if (!slurp(asf_path, &asf_text)) return not_found("cannot open ASF file " + asf_path);
  if (!slurp(amc_path, &amc_text)) return not_found("cannot open AMC file " + amc_path);
  auto asf = parse_asf(asf_text, scale);
  if (!asf.ok()) return asf.status().with_context(asf_path);
  auto m = parse_amc(amc_text, *asf, frame_time_s);
  if (!m.ok()) return m.status().with_context(amc_path);
  return m;
}

}  // namespace hoi::body
