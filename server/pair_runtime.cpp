#include "server/pair_runtime.h"

#include <numbers>

#include "core/map/map_file.h"
#include "core/retarget/preset.h"

namespace hoi::srv {

Placement Placement::from(const FloorPose& pose) {
  Placement p;
  p.rotation = Eigen::AngleAxisd(pose.yaw_deg * std::numbers::pi / 180.0, Vec3::UnitY());
  p.translation = pose.position;
  return p;
}

Placement Placement::inverse() const {
  Placement p;
  p.rotation = rotation.conjugate();
  p.translation = -(p.rotation * translation);
  return p;
}

Placement Placement::operator*(const Placement& inner) const {
  Placement p;
  p.rotation = rotation * inner.rotation;
  p.translation = rotation * inner.translation + translation;
  return p;
}

Result<std::shared_ptr<const PairRuntime>> PairRuntime::load(const PairConfig& pair,
                                                             const RoomConfig& room) {
  auto rt = std::make_shared<PairRuntime>();
  rt->config = pair;
  auto data = map::read_map_file(pair.map);
  if (!data.ok())
    return Status(data.status().code(), "pair '" + pair.id + "': " + data.status().message());
  auto sm = map::SpatialMap::create(std::move(data).value());
  if (!sm.ok())
    return Status(sm.status().code(), "pair '" + pair.id + "': " + sm.status().message());
  rt->map = *sm;
  rt->model = retarget::PairModel::create(rt->map);
  HOI_RETURN_IF_ERROR(retarget::apply_preset(pair.preset, &rt->options));
  rt->options.follow = pair.follow;
  rt->options.contact_distance_m = pair.contact_distance_m;
  rt->options.smoothness = pair.smoothness == "paper" ? retarget::SmoothnessForm::kPaper
                                                      : retarget::SmoothnessForm::kFollowPerson;
  HOI_RETURN_IF_ERROR(rt->options.validate());
  rt->capture_from_source = Placement::from(pair.capture_from_source);
  if (const ObjectConfig* o = room.find_object(pair.target_object))
    rt->room_from_target = Placement::from(o->room_from_object);
  return std::shared_ptr<const PairRuntime>(std::move(rt));
}

}  // namespace hoi::srv
