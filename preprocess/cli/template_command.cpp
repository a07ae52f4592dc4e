// `hoi-preprocess template chair|glass|bike|sit-motion|grasp-motion|ride-motion`: procedural
// test objects and scripted motions.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "core/assets/bike_template.h"
#include "core/assets/chair_template.h"
#include "core/assets/glass_template.h"
#include "core/assets/grasp_motion.h"
#include "core/assets/ride_motion.h"
#include "core/assets/sit_motion.h"
#include "preprocess/cli/command.h"
#include "preprocess/mesh_io.h"

namespace hoi::pre::cli {
namespace {

int write_template(const Result<geo::TriMesh>& mesh, const std::string& path) {
  if (!mesh.ok()) return fail(mesh.status());
  if (Status s = write_tri_mesh(path, *mesh); !s.ok()) return fail(s);
  std::printf("%s: %zu vertices, %zu triangles\n", path.c_str(), mesh->num_vertices(),
              mesh->num_triangles());
  return 0;
}

struct TemplateArgs {
  assets::ChairParams chair;
  assets::ChairTemplate chair_tmpl;
  std::string chair_out;
  assets::GlassParams glass;
  assets::GlassTemplate glass_tmpl;
  std::string glass_out;
  assets::SitDownParams sit;
  std::string sit_out;
  double sit_scale = 0.01;
  assets::GlassParams grasp_glass;
  assets::GraspParams grasp;
  std::string grasp_out;
  double grasp_scale = 0.01;
  assets::BikeParams bike;
  assets::BikeTemplate bike_tmpl;
  std::string bike_out;
  std::string bike_landmarks;
  assets::BikeParams ride_bike;
  assets::RideParams ride;
  std::string ride_out;
  std::string ride_feet;
  double ride_scale = 0.01;
};

void add_bike_options(CLI::App* c, assets::BikeParams* b) {
  c->add_option("--wheel-radius", b->wheel_radius_m, "metres");
  c->add_option("--bb-drop", b->bb_drop_m, "crank centre below the hubs, metres");
  c->add_option("--chainstay", b->chainstay_m, "rear hub behind the crank centre, metres");
  c->add_option("--front-centre", b->front_centre_m, "front hub ahead of the crank, metres");
  c->add_option("--saddle-height", b->saddle_height_m, "saddle top above the floor, metres");
  c->add_option("--saddle-setback", b->saddle_setback_m, "saddle centre behind the crank, metres");
  c->add_option("--reach", b->reach_m, "grips ahead of the crank centre, metres");
  c->add_option("--handlebar-height", b->handlebar_height_m, "grips above the floor, metres");
  c->add_option("--handlebar-width", b->handlebar_width_m, "grip centre to grip centre, metres");
  c->add_option("--crank-length", b->crank_length_m, "metres");
  c->add_option("--tube", b->tube_m, "frame tube side, metres");
}

std::string vec_json(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.9g, %.9g, %.9g]", v.x(), v.y(), v.z());
  return buf;
}

// The landmarks as JSON (object frame, metres, radians).
std::string landmarks_json(const assets::BikeLandmarks& l) {
  char num[256];
  std::snprintf(num, sizeof num,
                "  \"grip_radius_m\": %.9g,\n  \"crank_length_m\": %.9g,\n"
                "  \"right_crank_angle_rad\": %.9g,\n  \"pedal_x_m\": %.9g,\n"
                "  \"pedal_top_m\": %.9g\n",
                l.grip_radius_m, l.crank_length_m, l.right_crank_angle_rad, l.pedal_x_m,
                l.pedal_top_m);
  return "{\n  \"saddle_top\": " + vec_json(l.saddle_top) +
         ",\n  \"left_grip\": " + vec_json(l.left_grip) +
         ",\n  \"right_grip\": " + vec_json(l.right_grip) +
         ",\n  \"crank_centre\": " + vec_json(l.crank_centre) +
         ",\n  \"left_pedal\": " + vec_json(l.left_pedal) +
         ",\n  \"right_pedal\": " + vec_json(l.right_pedal) + ",\n" + num + "}\n";
}

int run_bike(const TemplateArgs& a) {
  auto bike = assets::make_bike(a.bike, a.bike_tmpl);
  if (!bike.ok()) return fail(bike.status());
  if (Status s = write_tri_mesh(a.bike_out, bike->mesh); !s.ok()) return fail(s);
  if (!a.bike_landmarks.empty()) {
    if (Status s = write_text(a.bike_landmarks, landmarks_json(bike->landmarks)); !s.ok())
      return fail(s);
  }
  const assets::BikeLandmarks& l = bike->landmarks;
  std::printf(
      "%s: %zu vertices, %zu triangles; saddle top (%.3f, %.3f, %.3f), grips (±%.3f, %.3f, "
      "%.3f), crank centre (0, %.3f, %.3f), crank %.3f m\n",
      a.bike_out.c_str(), bike->mesh.num_vertices(), bike->mesh.num_triangles(), l.saddle_top.x(),
      l.saddle_top.y(), l.saddle_top.z(), l.left_grip.x(), l.left_grip.y(), l.left_grip.z(),
      l.crank_centre.y(), l.crank_centre.z(), l.crank_length_m);
  return 0;
}

int run_ride_motion(const TemplateArgs& a) {
  auto bike = assets::make_bike(a.ride_bike, {.resolution = 0});
  if (!bike.ok()) return fail(bike.status());
  if (!(a.ride.seconds > 0 && a.ride.seconds <= 600 && a.ride.fps > 0 && a.ride.fps <= 240 &&
        a.ride.cadence_rpm >= 0 && a.ride.cadence_rpm <= 200)) {
    return fail(
        invalid_argument("--seconds in (0, 600], --fps in (0, 240], --cadence in [0, 200]"));
  }
  const assets::RideMotion m = assets::make_ride_motion(bike->landmarks, a.ride);
  double worst = 0.0;
  for (double e : m.foot_error_m) worst = std::max(worst, e);
  if (worst > 1e-6) {
    return fail(invalid_argument("the pedals are out of the rider's reach on this bike (a foot " +
                                 std::to_string(worst) +
                                 " m from its pedal): lower the saddle or shorten the cranks"));
  }
  if (Status st = body::write_bvh(a.ride_out, m.motion, a.ride_scale); !st.ok()) return fail(st);
  if (!a.ride_feet.empty()) {
    // Per frame, where the balls of the feet go: each pedal's top plus the sole.
    std::string csv = "frame,left_x,left_y,left_z,right_x,right_y,right_z\n";
    char line[256];
    const Vec3 sole(0.0, a.ride.sole_m, 0.0);
    for (std::size_t f = 0; f < m.left_pedal.size(); ++f) {
      const Vec3 l = m.left_pedal[f] + sole;
      const Vec3 r = m.right_pedal[f] + sole;
      std::snprintf(line, sizeof line, "%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", f, l.x(), l.y(),
                    l.z(), r.x(), r.y(), r.z());
      csv += line;
    }
    if (Status st = write_text(a.ride_feet, csv); !st.ok()) return fail(st);
  }
  std::printf("%s: %zu frames at %.0f rpm, feet on the pedals, wrists %.3f m from the grips\n",
              a.ride_out.c_str(), m.motion.frames.size(), a.ride.cadence_rpm, m.wrist_to_grip_m);
  return 0;
}

int run_sit_motion(const TemplateArgs& a) {
  const body::Motion m = assets::make_sit_down_motion(a.sit);
  if (Status st = body::write_bvh(a.sit_out, m, a.sit_scale); !st.ok()) return fail(st);
  std::printf("%s: %zu frames, seated from frame %d\n", a.sit_out.c_str(), m.frames.size(),
              a.sit.stand_frames + a.sit.descend_frames);
  return 0;
}

int run_grasp_motion(const TemplateArgs& a) {
  auto g = assets::make_glass(a.grasp_glass);
  if (!g.ok()) return fail(g.status());
  if (a.grasp.frames < 3) return fail(invalid_argument("--frames must be at least 3"));
  const assets::GraspMotion m = assets::make_grasp_motion(*g, a.grasp);
  if (Status st = body::write_bvh(a.grasp_out, m.motion, a.grasp_scale); !st.ok()) return fail(st);
  int touching = 0;
  for (const std::uint8_t t : m.touching) touching += std::popcount(static_cast<unsigned>(t));
  std::printf("%s: %zu frames, %d fingertip contacts\n", a.grasp_out.c_str(),
              m.motion.frames.size(), touching);
  return 0;
}

}  // namespace

Command add_template_command(CLI::App& app) {
  auto a = std::make_shared<TemplateArgs>();
  auto* tmpl = app.add_subcommand("template", "Write a procedural test object");
  tmpl->require_subcommand(1);
  auto* tc =
      tmpl->add_subcommand("chair", "Parametric chair (same triangulation for all parameters)");
  tc->add_option("--out", a->chair_out, "Output mesh file")->required();
  tc->add_option("--seat-height", a->chair.seat_height_m, "metres");
  tc->add_option("--seat-width", a->chair.seat_width_m, "metres");
  tc->add_option("--seat-depth", a->chair.seat_depth_m, "metres");
  tc->add_option("--seat-thickness", a->chair.seat_thickness_m, "metres");
  tc->add_option("--back-height", a->chair.back_height_m, "metres above the seat");
  tc->add_option("--back-angle", a->chair.back_angle_rad, "radians, backward tilt");
  tc->add_option("--leg-thickness", a->chair.leg_thickness_m, "metres");
  tc->add_option("--armrest-height", a->chair.armrest_height_m, "metres above the seat");
  tc->add_flag("--armrests", a->chair_tmpl.armrests, "Cantilevered armrests (another template)");
  tc->add_option("--resolution", a->chair_tmpl.resolution, "Subdivision level 1..8 (default 2)");
  auto* tg = tmpl->add_subcommand("glass", "Parametric glass (solid of revolution with a cavity)");
  tg->add_option("--out", a->glass_out, "Output mesh file")->required();
  tg->add_option("--height", a->glass.height_m, "metres");
  tg->add_option("--bottom-radius", a->glass.bottom_radius_m, "metres");
  tg->add_option("--top-radius", a->glass.top_radius_m, "metres");
  tg->add_option("--wall", a->glass.wall_thickness_m, "metres");
  tg->add_option("--base", a->glass.base_thickness_m, "metres");
  tg->add_option("--segments", a->glass_tmpl.segments, "around the axis");
  auto* ts = tmpl->add_subcommand("sit-motion", "Scripted SMPL-22 sit-down motion (BVH)");
  ts->add_option("--out", a->sit_out, "Output BVH file")->required();
  ts->add_option("--seat-height", a->sit.seat_height_m, "metres (default 0.45)");
  ts->add_option("--body-height", a->sit.body_height_m, "metres (default 1.75)");
  ts->add_option("--units", a->sit_scale, "metres per BVH unit (default 0.01: centimetres)");
  auto* tgm = tmpl->add_subcommand(
      "grasp-motion", "Scripted MANO-16 hand grasping a template glass and sliding on it (BVH)");
  tgm->add_option("--out", a->grasp_out, "Output BVH file")->required();
  tgm->add_option("--height", a->grasp_glass.height_m,
                  "the glass's height, metres (as template glass)");
  tgm->add_option("--bottom-radius", a->grasp_glass.bottom_radius_m, "metres");
  tgm->add_option("--top-radius", a->grasp_glass.top_radius_m, "metres");
  tgm->add_option("--wall", a->grasp_glass.wall_thickness_m, "metres");
  tgm->add_option("--base", a->grasp_glass.base_thickness_m, "metres");
  tgm->add_option("--grasp-height", a->grasp.grasp_height_m,
                  "centre of the slide along the glass, metres");
  tgm->add_option("--slide", a->grasp.slide_m, "slide amplitude, metres");
  tgm->add_option("--frames", a->grasp.frames, "number of frames (30 fps)");
  tgm->add_option("--units", a->grasp_scale, "metres per BVH unit (default 0.01: centimetres)");
  auto* tb =
      tmpl->add_subcommand("bike", "Parametric bicycle (same triangulation for all parameters)");
  tb->add_option("--out", a->bike_out, "Output mesh file")->required();
  tb->add_option("--landmarks", a->bike_landmarks,
                 "Also write the landmarks (saddle top, grips, crank, pedals) as JSON");
  add_bike_options(tb, &a->bike);
  tb->add_option("--resolution", a->bike_tmpl.resolution, "Subdivision levels 0..2 (default 1)");
  auto* tr = tmpl->add_subcommand(
      "ride-motion", "Scripted SMPL-22 riding motion on a template bike (BVH; bike options)");
  tr->add_option("--out", a->ride_out, "Output BVH file")->required();
  tr->add_option("--feet", a->ride_feet,
                 "Also write, per frame, where the balls of the feet go (pedal tops plus the sole) "
                 "as CSV");
  add_bike_options(tr, &a->ride_bike);
  tr->add_option("--cadence", a->ride.cadence_rpm, "crank turns per minute (default 70)");
  tr->add_option("--seconds", a->ride.seconds, "length (default 3)");
  tr->add_option("--fps", a->ride.fps, "frames per second (default 30)");
  tr->add_option("--units", a->ride_scale, "metres per BVH unit (default 0.01: centimetres)");
  return {tmpl, [a, tc, tg, ts, tgm, tb, tr] {
            if (tc->parsed())
              return write_template(assets::make_chair(a->chair, a->chair_tmpl), a->chair_out);
            if (tg->parsed())
              return write_template(assets::make_glass(a->glass, a->glass_tmpl), a->glass_out);
            if (ts->parsed()) return run_sit_motion(*a);
            if (tgm->parsed()) return run_grasp_motion(*a);
            if (tb->parsed()) return run_bike(*a);
            if (tr->parsed()) return run_ride_motion(*a);
            return 0;
          }};
}

}  // namespace hoi::pre::cli
