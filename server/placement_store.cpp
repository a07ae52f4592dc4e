#include "server/placement_store.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "protocol/codec.h"
#include "server/registry.h"

namespace hoi::srv {

namespace fs = std::filesystem;

namespace {

// A room is not larger than this; a farther placement is a unit mix-up (cm, mm) or garbage.
constexpr double kMaxDistanceM = 100.0;
// The object's origin lies on the floor; a hit-test on the floor lands within centimetres of
// y = 0, so a metre off is a tap on a table or a wall, not the floor.
constexpr double kMaxHeightM = 1.0;

}  // namespace

Status PlacementStore::load() {
  std::lock_guard lock(mu_);
  placements_.clear();
  corrupt_ = false;
  std::error_code ec;
  if (!fs::exists(path(), ec)) return Status();
  std::ifstream in(path(), std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  hoi::v1::PlacementFile file;
  const auto st = google::protobuf::util::JsonStringToMessage(text.str(), &file);
  std::string why;
  if (!in || !st.ok()) {
    why = !in ? "cannot be read" : std::string(st.message());
  } else if (file.version() != 1) {
    why = "version " + std::to_string(file.version());
  }
  std::map<std::string, FloorPose> read;
  for (const auto& p : file.placements()) {
    if (!why.empty()) break;
    if (Status s = validate_placement(p); !s.ok()) {
      why = s.message();
      break;
    }
    read[p.object_id()] = FloorPose{Vec3(p.x(), p.y(), p.z()), p.yaw_deg()};
  }
  if (!why.empty()) {
    corrupt_ = true;
    return data_loss(path() + " is corrupt or of an unknown version (" + why +
                     "); room.yaml's placements serve and placement writes are refused until "
                     "it is fixed or removed");
  }
  placements_ = std::move(read);
  return Status();
}

std::map<std::string, FloorPose> PlacementStore::all() const {
  std::lock_guard lock(mu_);
  return placements_;
}

Status PlacementStore::write_locked(const std::map<std::string, FloorPose>& next) {
  if (corrupt_) return failed_precondition(path() + " is corrupt; fix or remove it first");
  hoi::v1::PlacementFile file;
  file.set_version(1);
  for (const auto& [id, pose] : next) {
    auto* p = file.add_placements();
    p->set_object_id(id);
    p->set_x(pose.position.x());
    p->set_y(pose.position.y());
    p->set_z(pose.position.z());
    p->set_yaw_deg(pose.yaw_deg);
  }
  std::string json;
  google::protobuf::util::JsonPrintOptions opt;
  opt.add_whitespace = true;
  opt.preserve_proto_field_names = true;
  opt.always_print_primitive_fields = true;  // a placement at x = 0 still says x
  if (!google::protobuf::util::MessageToJsonString(file, &json, opt).ok())
    return internal_error("placements encoding failed");
  std::error_code ec;
  fs::create_directories(dir_, ec);
  return write_file_atomically(path(), json);
}

Status PlacementStore::set(const std::string& object_id, const FloorPose& pose) {
  std::lock_guard lock(mu_);
  std::map<std::string, FloorPose> next = placements_;
  next[object_id] = pose;
  HOI_RETURN_IF_ERROR(write_locked(next));
  placements_ = std::move(next);
  return Status();
}

Status PlacementStore::clear(const std::string& object_id) {
  std::lock_guard lock(mu_);
  std::map<std::string, FloorPose> next = placements_;
  if (next.erase(object_id) == 0)
    return not_found("object '" + object_id + "' has no stored placement");
  HOI_RETURN_IF_ERROR(write_locked(next));
  placements_ = std::move(next);
  return Status();
}

Status validate_placement(const hoi::v1::ObjectPlacement& p) {
  if (!wire::valid_name(p.object_id())) {
    return invalid_argument(
        "placement.object_id: must be 1-64 characters of [A-Za-z0-9_.-], got '" + p.object_id() +
        "'");
  }
  for (const auto& [name, v] : {std::pair{"x", p.x()}, {"y", p.y()}, {"z", p.z()}}) {
    if (!std::isfinite(v))
      return invalid_argument(std::string("placement.") + name + ": not finite");
  }
  if (!std::isfinite(p.yaw_deg())) return invalid_argument("placement.yaw_deg: not finite");
  for (const auto& [name, v] : {std::pair{"x", p.x()}, {"z", p.z()}}) {
    if (std::abs(v) > kMaxDistanceM) {
      return invalid_argument(std::string("placement.") + name + ": " + std::to_string(v) +
                              " m is more than 100 m from the room's origin (metres, not cm?)");
    }
  }
  if (std::abs(p.y()) > kMaxHeightM) {
    return invalid_argument("placement.y: " + std::to_string(p.y()) +
                            " m is more than 1 m off the floor (an object's origin is on it)");
  }
  if (std::abs(p.yaw_deg()) > 360.0) {
    return invalid_argument("placement.yaw_deg: " + std::to_string(p.yaw_deg()) +
                            " is outside [-360, 360] degrees");
  }
  return Status();
}

std::vector<std::string> apply_stored_placements(const std::map<std::string, FloorPose>& stored,
                                                 RoomConfig* room) {
  std::vector<std::string> unknown;
  for (const auto& entry : stored) {
    const std::string& id = entry.first;
    const FloorPose& pose = entry.second;
    auto it = std::find_if(room->objects.begin(), room->objects.end(),
                           [&id](const ObjectConfig& o) { return o.id == id; });
    if (it == room->objects.end()) {
      unknown.push_back(id);
      continue;
    }
    if (!it->config_room_from_object) it->config_room_from_object = it->room_from_object;
    it->room_from_object = pose;
  }
  return unknown;
}

}  // namespace hoi::srv
