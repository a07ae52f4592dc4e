// hoi-retarget: retargets a motion file through a spatial map, without the network.
//   hoi-retarget --motion in.bvh [--map pair.hoimap] --out out.bvh [--metrics m.json] ...
// Links core only (no TetGen). See README "hoi-retarget".
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "clients/hoi_retarget/motion_quality.h"
#include "core/body/asf_amc.h"
#include "core/body/bvh.h"
#include "core/body/joint_map.h"
#include "core/body/object_track.h"
#include "core/map/map_file.h"
#include "core/retarget/preset.h"
#include "core/retarget/retargeter.h"
#include "protocol/codec.h"
#include "protocol/recording.h"

namespace {

using hoi::Status;

// A .hoirec recording (rig or subscriber) as a Motion in metres, written back as BVH with
// ZXY rotation channels (root: position too).
hoi::Result<hoi::body::Motion> load_recording(const std::string& path,
                                              const std::string& performer) {
  HOI_ASSIGN_OR_RETURN(auto envelopes, hoi::wire::read_recording(path));
  HOI_ASSIGN_OR_RETURN(auto rec, hoi::wire::recorded_motion(envelopes, performer));
  hoi::body::Motion m;
  HOI_ASSIGN_OR_RETURN(m.skeleton, hoi::wire::decode_skeleton(rec.skeleton));
  m.frame_time_s = rec.frame_time_s;
  m.channels = hoi::body::zxy_channels(m.skeleton);
  hoi::body::Pose pose = hoi::body::Pose::rest(m.skeleton);
  for (std::size_t i = 0; i < rec.frames.size(); ++i) {
    if (Status s = hoi::wire::decode_frame(rec.frames[i], m.skeleton.num_joints(), &pose);
        !s.ok()) {
      return hoi::invalid_argument(path + ": frame " + std::to_string(i) + ": " + s.message());
    }
    m.frames.push_back(pose);
  }
  return m;
}
using hoi::Vec3;

int fail(const Status& s) {
  std::fprintf(stderr, "hoi-retarget: %s\n", s.to_string().c_str());
  return s.code() == hoi::StatusCode::kInvalidArgument || s.code() == hoi::StatusCode::kNotFound
             ? 2
             : 1;
}

// "X,Y,Z,YAW" (metres, degrees about +Y) -> frame_from_object.
struct ObjectPose {
  Vec3 t = Vec3::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
};
hoi::Result<ObjectPose> parse_pose(const std::string& text, const char* what) {
  double x = 0, y = 0, z = 0, yaw = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf%c", &x, &y, &z, &yaw, &tail) != 4 ||
      !std::isfinite(x + y + z + yaw)) {
    return hoi::invalid_argument(std::string(what) + " must be X,Y,Z,YAW (metres, degrees), got '" +
                                 text + "'");
  }
  ObjectPose p;
  p.t = Vec3(x, y, z);
  p.r = Eigen::AngleAxisd(yaw * std::numbers::pi / 180.0, Vec3::UnitY());
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hoi-retarget: retarget a motion onto another object through a spatial map"};
  std::string motion_path, map_path, joint_map = "auto", out_path, metrics_path, skeleton_path;
  std::string source_pose_text = "0,0,0,0", target_pose_text, preset = "chair",
              smoothness = "follow-person";
  double scale = 0.0, follow = 1.0, contact = -1.0;
  app.add_option("--motion", motion_path, "Input motion: BVH, AMC (with --skeleton) or .hoirec")
      ->required();
  std::string performer;
  app.add_option("--performer", performer, "Performer in a .hoirec with several");
  app.add_option("--skeleton", skeleton_path, "ASF skeleton, for AMC motions");
  app.add_option("--map", map_path, ".hoimap spatial map (default: the identity map)");
  app.add_option("--joint-map", joint_map,
                 "cmu|mixamo|unity|cc|asf|smpl|auto or a file of 'role = joint' lines");
  app.add_option("--scale", scale,
                 "Metres per file unit (default: guessed from the skeleton's size)");
  app.add_option("--source-pose", source_pose_text,
                 "Source object in the motion's frame: X,Y,Z,YAW");
  app.add_option("--target-pose", target_pose_text,
                 "Target object in the output's frame (default: as the source)");
  std::string source_poses_path, target_poses_path;
  app.add_option("--source-poses", source_poses_path,
                 "CSV of the source object's pose per frame (FRAME,X,Y,Z,QX,QY,QZ,QW; a lifted, "
                 "tilted glass): the target moves as the source moved from --source-pose");
  app.add_option("--target-poses", target_poses_path,
                 "Write the target object's pose per frame as CSV (FRAME,X,Y,Z,QX,QY,QZ,QW)");
  app.add_option("--preset", preset, "Energy weights: chair|bike|hand-glass");
  std::string weights_text;
  app.add_option("--weights", weights_text,
                 "λp,λd,λθ,λb of Eq. 3, overriding the preset's (e.g. 1.3,1,0.9,0: no balance)");
  app.add_option("--follow", follow, "w of Eq. 2 in (0, 1]; 1 turns the follower off");
  app.add_option("--smoothness", smoothness, "follow-person (identity-preserving) or paper");
  app.add_option("--contact-distance", contact, "Contact distance in metres (default 0.12)");
  app.add_option("--out", out_path, "Output BVH (the input's hierarchy, units and frame rate)");
  std::string baseline = "ours", frames_path, positions_path;
  app.add_option(
      "--baseline", baseline,
      "ours (default) | copy: the unretargeted motion | no-ik: every joint through f_M, no solve "
      "(bone lengths not kept; no BVH)");
  app.add_option("--frames", frames_path, "Write per-frame measurements as CSV");
  app.add_option(
      "--positions", positions_path,
      "Write joint positions as CSV: person in the source object's frame, avatar in the target's");
  double out_units = 0.0;
  app.add_option("--out-units", out_units,
                 "Metres per unit of the output BVH (default: the input's)");
  app.add_option("--metrics", metrics_path, "Write quality metrics as JSON");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (baseline != "ours" && baseline != "copy" && baseline != "no-ik") {
    return fail(
        hoi::invalid_argument("--baseline must be ours, copy or no-ik, got '" + baseline + "'"));
  }
  if (baseline == "no-ik" && !out_path.empty()) {
    return fail(hoi::invalid_argument(
        "--baseline no-ik has no joint rotations to write as BVH; drop --out"));
  }
  if (out_path.empty() && metrics_path.empty() && frames_path.empty() && positions_path.empty() &&
      target_poses_path.empty()) {
    return fail(hoi::invalid_argument(
        "nothing to write: give --out, --metrics, --frames, --positions or --target-poses"));
  }
  const std::string ext = motion_path.size() >= 4 ? motion_path.substr(motion_path.size() - 4) : "";
  const bool amc = ext == ".amc" || ext == ".AMC";
  const bool hoirec =
      motion_path.size() >= 7 && motion_path.substr(motion_path.size() - 7) == ".hoirec";
  if (amc && skeleton_path.empty())
    return fail(hoi::invalid_argument("an AMC motion needs --skeleton file.asf"));
  auto load = [&](double s) -> hoi::Result<hoi::body::Motion> {
    if (hoirec) return load_recording(motion_path, performer);  // always metres
    return amc ? hoi::body::read_asf_amc(skeleton_path, motion_path, s)
               : hoi::body::read_bvh(motion_path, s);
  };
  // Units: read once in file units to guess, then in metres.
  double metres_per_unit = hoirec ? 1.0 : scale;
  if (metres_per_unit <= 0) {
    auto raw = load(1.0);
    if (!raw.ok()) return fail(raw.status());
    metres_per_unit = hoi::body::guess_metres_per_unit(raw->skeleton);
    std::fprintf(stderr, "hoi-retarget: --scale not given; guessed %g m per unit\n",
                 metres_per_unit);
  }
  auto motion = load(metres_per_unit);
  if (!motion.ok()) return fail(motion.status());
  std::vector<std::pair<std::string, std::string>> overrides;
  std::string table = joint_map;
  if (joint_map != "cmu" && joint_map != "mixamo" && joint_map != "unity" && joint_map != "cc" &&
      joint_map != "asf" && joint_map != "smpl" && joint_map != "auto" && joint_map != "mano") {
    std::ifstream in(joint_map);
    if (!in) return fail(hoi::not_found("joint map file " + joint_map + " does not exist"));
    std::stringstream ss;
    ss << in.rdbuf();
    auto parsed = hoi::body::parse_joint_map_overrides(ss.str());
    if (!parsed.ok()) return fail(parsed.status());
    overrides = *parsed;
    table = "auto";
  }
  // MANO-16 hands (e.g. hoi-preprocess template grasp-motion) have no SMPL roles: joint i
  // must be MANO role i.
  const bool mano = joint_map == "mano";
  if (mano) {
    if (motion->skeleton.num_joints() != hoi::body::kManoJoints) {
      return fail(hoi::invalid_argument("--joint-map mano needs a 16-joint MANO hand, got " +
                                        std::to_string(motion->skeleton.num_joints()) + " joints"));
    }
    for (int j = 0; j < hoi::body::kManoJoints; ++j) {
      if (motion->skeleton.name(j) != hoi::body::mano_name(j)) {
        return fail(hoi::invalid_argument("--joint-map mano: joint " + std::to_string(j) + " is '" +
                                          motion->skeleton.name(j) + "', expected '" +
                                          std::string(hoi::body::mano_name(j)) + "'"));
      }
    }
    table = "auto";
  }
  auto roles = mano ? hoi::Result<hoi::body::JointMap>(hoi::body::JointMap{})
                    : hoi::body::make_smpl_joint_map(motion->skeleton, table, overrides);
  if (!roles.ok()) return fail(roles.status());
  std::shared_ptr<const hoi::map::SpatialMap> map;
  if (!map_path.empty()) {
    auto data = hoi::map::read_map_file(map_path);
    if (!data.ok()) return fail(data.status());
    auto sm = hoi::map::SpatialMap::create(std::move(data).value());
    if (!sm.ok()) return fail(sm.status());
    map = *sm;
  }
  hoi::retarget::RetargetOptions opt;
  // The preset's weights (overridden by --weights below) and floor rule.
  if (Status s = hoi::retarget::apply_preset(preset, &opt); !s.ok()) return fail(s);
  if (!weights_text.empty()) {
    double w[4];
    char tail = 0;
    if (std::sscanf(weights_text.c_str(), "%lf,%lf,%lf,%lf%c", &w[0], &w[1], &w[2], &w[3], &tail) !=
            4 ||
        !(w[0] >= 0 && w[1] >= 0 && w[2] >= 0 && w[3] >= 0 &&
          std::isfinite(w[0] + w[1] + w[2] + w[3]))) {
      return fail(hoi::invalid_argument(
          "--weights must be four non-negative numbers LP,LD,LT,LB, got '" + weights_text + "'"));
    }
    opt.weights = {w[0], w[1], w[2], w[3]};
  }
  opt.follow = follow;
  if (contact >= 0) opt.contact_distance_m = contact;
  if (smoothness == "paper") {
    opt.smoothness = hoi::retarget::SmoothnessForm::kPaper;
  } else if (smoothness != "follow-person") {
    return fail(hoi::invalid_argument("--smoothness must be follow-person or paper"));
  }
  auto source_pose = parse_pose(source_pose_text, "--source-pose");
  if (!source_pose.ok()) return fail(source_pose.status());
  auto target_pose =
      parse_pose(target_pose_text.empty() ? source_pose_text : target_pose_text, "--target-pose");
  if (!target_pose.ok()) return fail(target_pose.status());
  std::vector<hoi::body::RigidPose> source_poses, target_poses;
  if (!source_poses_path.empty()) {
    auto read = hoi::body::read_object_track(source_poses_path, motion->frames.size());
    if (!read.ok()) return fail(read.status());
    source_poses = std::move(read).value();
  }
  const hoi::retarget::RoleSet role_set =
      mano ? hoi::retarget::mano_roles() : hoi::retarget::smpl_roles(*roles);
  auto rt = hoi::retarget::Retargeter::create(motion->skeleton, role_set, map, opt);
  if (!rt.ok()) return fail(rt.status());

  const hoi::geo::TriMesh i1 = map ? map->data().inner_source() : hoi::geo::TriMesh{};
  const hoi::geo::TriMesh i2 = map ? map->data().inner_target() : hoi::geo::TriMesh{};
  hoi::quality::MotionQuality metrics(
      motion->skeleton, role_set, role_set.smpl ? &(*rt)->mass_model() : nullptr,
      map ? &i1 : nullptr, map ? &i2 : nullptr, opt.contact_distance_m, motion->frame_time_s,
      opt.floor_contacts);
  if (map) metrics.set_raw_target(&map->data().target_field);
  hoi::body::Motion out = *motion;
  hoi::body::Pose person, avatar;
  const int nj = motion->skeleton.num_joints();
  hoi::body::FkState person_fk;
  person_fk.resize(nj);
  std::vector<hoi::Vec3> mapped(static_cast<std::size_t>(nj));
  std::vector<std::int32_t> hints(static_cast<std::size_t>(nj), -1);
  std::vector<hoi::map::Region> regions(static_cast<std::size_t>(nj));
  std::string positions_csv;
  if (!positions_path.empty()) positions_csv = "frame,joint,name,parent,role,px,py,pz,ax,ay,az\n";
  std::vector<std::string> role_of(static_cast<std::size_t>(nj));
  for (std::size_t r = 0; r < role_set.joint.size(); ++r) {
    if (role_set.joint[r] < 0) continue;
    role_of[static_cast<std::size_t>(role_set.joint[r])] =
        mano ? std::string(hoi::body::mano_name(static_cast<int>(r)))
             : std::string(hoi::body::smpl_name(static_cast<hoi::body::Smpl>(r)));
  }
  long rejected = 0;
  for (std::size_t f = 0; f < motion->frames.size(); ++f) {
    // motion frame -> source object frame (where --source-poses puts the object at this frame).
    const ObjectPose src = source_poses.empty()
                               ? *source_pose
                               : ObjectPose{source_poses[f].position, source_poses[f].rotation};
    person = motion->frames[f];
    person.root_position = src.r.conjugate() * (person.root_position - src.t);
    person.local_rotations[0] = src.r.conjugate() * person.local_rotations[0];
    // The target moves, in its own frame, as the source did from --source-pose.
    ObjectPose dst = *target_pose;
    if (!source_poses.empty()) {
      const Eigen::Quaterniond dr = source_pose->r.conjugate() * src.r;
      const Vec3 dt = source_pose->r.conjugate() * (src.t - source_pose->t);
      dst.t = target_pose->r * dt + target_pose->t;
      dst.r = target_pose->r * dr;
    }
    if (!target_poses_path.empty()) target_poses.push_back({dst.t, dst.r});
    hoi::retarget::FrameStats stats;
    const std::vector<hoi::Vec3>* avatar_positions = nullptr;
    if (baseline == "ours") {
      const Status s = (*rt)->step(person, &avatar, &stats);
      if (!s.ok()) {
        ++rejected;
        std::fprintf(stderr, "hoi-retarget: frame %zu skipped: %s\n", f, s.message().c_str());
        continue;
      }
      metrics.add_frame(person, avatar, (*rt)->targets(), stats);
    } else {
      // Baselines: no solve. copy keeps the person's joints; no-ik sends each through f_M.
      hoi::body::forward_kinematics(motion->skeleton, person, &person_fk);
      stats.solved = true;
      const auto t0 = std::chrono::steady_clock::now();
      if (baseline == "copy" || !map) {
        mapped = person_fk.positions;
      } else {
        map->map_points(person_fk.positions, mapped, regions, hints);
      }
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      metrics.add_frame(person_fk.positions, mapped, nullptr, stats, baseline == "copy" ? 0.0 : ms);
      avatar = person;
      avatar_positions = &mapped;
    }
    if (!positions_path.empty()) {
      hoi::body::FkState pf, af;
      pf.resize(nj);
      af.resize(nj);
      hoi::body::forward_kinematics(motion->skeleton, person, &pf);
      hoi::body::forward_kinematics(motion->skeleton, avatar, &af);
      const std::vector<hoi::Vec3>& ap =
          avatar_positions != nullptr ? *avatar_positions : af.positions;
      char line[512];
      for (int j = 0; j < nj; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        std::snprintf(line, sizeof line, "%zu,%d,%s,%d,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", f, j,
                      motion->skeleton.name(j).c_str(), motion->skeleton.parent(j),
                      role_of[jj].c_str(), pf.positions[jj].x(), pf.positions[jj].y(),
                      pf.positions[jj].z(), ap[jj].x(), ap[jj].y(), ap[jj].z());
        positions_csv += line;
      }
    }
    // target object frame -> output frame.
    hoi::body::Pose& o = out.frames[f];
    o = avatar;
    o.root_position = dst.r * avatar.root_position + dst.t;
    o.local_rotations[0] = dst.r * avatar.local_rotations[0];
  }
  if (!out_path.empty()) {
    if (Status w = hoi::body::write_bvh(out_path, out, out_units > 0 ? out_units : metres_per_unit);
        !w.ok())
      return fail(w);
  }
  auto write_text = [](const std::string& path, const std::string& text) -> Status {
    std::ofstream m(path);
    m << text;
    if (!m) return hoi::Status(hoi::StatusCode::kUnavailable, "cannot write " + path);
    return Status();
  };
  if (!metrics_path.empty()) {
    if (Status w = write_text(metrics_path, metrics.json(baseline)); !w.ok()) return fail(w);
  }
  if (!frames_path.empty()) {
    if (Status w = write_text(frames_path, metrics.frames_csv()); !w.ok()) return fail(w);
  }
  if (!positions_path.empty()) {
    if (Status w = write_text(positions_path, positions_csv); !w.ok()) return fail(w);
  }
  if (!target_poses_path.empty()) {
    if (Status w = write_text(target_poses_path, hoi::body::object_track_csv(target_poses));
        !w.ok())
      return fail(w);
  }
  const auto& c = (*rt)->counters();
  std::printf("%s: %zu frames retargeted (%s; %ld rejected, %llu failed solves)\n",
              out_path.empty() ? "(no BVH)" : out_path.c_str(),
              motion->frames.size() - static_cast<std::size_t>(rejected), baseline.c_str(),
              rejected, static_cast<unsigned long long>(c.failed_solves));
  return 0;
}
