#include "core/body/object_track.h"

#include <cmath>
#include <cstdio>
#include <fstream>

namespace hoi::body {

Result<std::vector<RigidPose>> read_object_track(const std::string& path, std::size_t frames) {
  std::ifstream in(path);
  if (!in) return not_found("object track: cannot read " + path);
  std::vector<RigidPose> out;
  out.reserve(frames);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1 || line.empty()) continue;  // the header
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    long frame = -1;
    double v[7];
    char tail = 0;
    if (std::sscanf(line.c_str(), "%ld,%lf,%lf,%lf,%lf,%lf,%lf,%lf%c", &frame, &v[0], &v[1], &v[2],
                    &v[3], &v[4], &v[5], &v[6], &tail) != 8) {
      std::string message = where;
      message += "expected FRAME,X,Y,Z,QX,QY,QZ,QW, got '";
      message += line;
      message += "'";
      return invalid_argument(message);
    }
    if (frame != static_cast<long>(out.size())) {
      return invalid_argument(where + "frame " + std::to_string(frame) + " where frame " +
                              std::to_string(out.size()) + " comes next (one row a frame)");
    }
    RigidPose p;
    p.position = Vec3(v[0], v[1], v[2]);
    p.rotation = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    const double n2 = p.rotation.squaredNorm();
    if (!p.position.allFinite() || p.position.norm() > 1000.0 || !std::isfinite(n2) || n2 < 0.25 ||
        n2 > 4.0) {
      return invalid_argument(where +
                              "not a pose (finite, within 1 km, a unit quaternion x, y, z, w)");
    }
    p.rotation.normalize();
    out.push_back(p);
  }
  if (out.size() != frames) {
    return invalid_argument("object track " + path + " has " + std::to_string(out.size()) +
                            " frames; the motion has " + std::to_string(frames));
  }
  return out;
}

std::string object_track_csv(const std::vector<RigidPose>& track) {
  std::string out = "frame,x,y,z,qx,qy,qz,qw\n";
  char row[256];
  for (std::size_t f = 0; f < track.size(); ++f) {
    const RigidPose& p = track[f];
    std::snprintf(row, sizeof row, "%zu,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f\n", f, p.position.x(),
                  p.position.y(), p.position.z(), p.rotation.x(), p.rotation.y(), p.rotation.z(),
                  p.rotation.w());
    out += row;
  }
  return out;
}

}  // namespace hoi::body
