// `hoi-preprocess template chair|glass|sit-motion|grasp-motion`: procedural test objects and
// scripted motions.
#include <bit>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "core/assets/chair_template.h"
#include "core/assets/glass_template.h"
#include "core/assets/grasp_motion.h"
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
};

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
  return {tmpl, [a, tc, tg, ts, tgm] {
            if (tc->parsed())
              return write_template(assets::make_chair(a->chair, a->chair_tmpl), a->chair_out);
            if (tg->parsed())
              return write_template(assets::make_glass(a->glass, a->glass_tmpl), a->glass_out);
            if (ts->parsed()) return run_sit_motion(*a);
            if (tgm->parsed()) return run_grasp_motion(*a);
            return 0;
          }};
}

}  // namespace hoi::pre::cli
