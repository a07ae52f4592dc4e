#include "core/assets/bike_template.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "core/geometry/self_intersection.h"

namespace hoi::assets {
namespace {

using Quad = std::array<std::int32_t, 4>;

// A closed quad surface grown as a tree of boxes. Every quad is counter-clockwise seen from
// outside; extruding a quad replaces it by a box's four sides and its far face, so the surface
// stays closed and a ball.
class BoxTree {
 public:
  struct Extrusion {
    int top = -1;
    std::array<int, 4> sides{};  ///< side i stands on the base's edge (corner i, corner i+1)
  };

  // A box around `centre` with the orthonormal right-handed axes e[0..2] and half sizes h;
  // its faces in the order +e0, -e0, +e1, -e1, +e2, -e2.
  std::array<int, 6> box(const Vec3& centre, const std::array<Vec3, 3>& e, const Vec3& h) {
    std::array<std::int32_t, 8> v{};
    for (int i = 0; i < 8; ++i) {
      const Vec3 s((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
      v[static_cast<std::size_t>(i)] =
          vertex(centre + s.x() * h.x() * e[0] + s.y() * h.y() * e[1] + s.z() * h.z() * e[2]);
    }
    auto at = [&](int s0, int s1, int s2) {
      return v[static_cast<std::size_t>((s0 > 0 ? 1 : 0) | (s1 > 0 ? 2 : 0) | (s2 > 0 ? 4 : 0))];
    };
    // Face +e_a: corners (−,−), (+,−), (+,+), (−,+) in the next two axes (cyclic), which is
    // counter-clockwise seen from +e_a; −e_a the reverse.
    std::array<int, 6> faces{};
    for (int a = 0; a < 3; ++a) {
      auto corner = [&](int sa, int sb, int sc) {
        std::array<int, 3> s{};
        s[static_cast<std::size_t>(a)] = sa;
        s[static_cast<std::size_t>((a + 1) % 3)] = sb;
        s[static_cast<std::size_t>((a + 2) % 3)] = sc;
        return at(s[0], s[1], s[2]);
      };
      faces[2 * static_cast<std::size_t>(a)] =
          add({corner(1, -1, -1), corner(1, 1, -1), corner(1, 1, 1), corner(1, -1, 1)});
      faces[2 * static_cast<std::size_t>(a) + 1] =
          add({corner(-1, -1, -1), corner(-1, -1, 1), corner(-1, 1, 1), corner(-1, 1, -1)});
    }
    return faces;
  }

  // Extrudes face f: its corners c_i go to `to_centre` + m (c_i − centre(f)).
  Extrusion extrude(int f, const Vec3& to_centre, const Eigen::Matrix3d& m) {
    const Quad base = quads_[static_cast<std::size_t>(f)];
    live_[static_cast<std::size_t>(f)] = false;
    const Vec3 c = centre(f);
    Quad top{};
    for (std::size_t i = 0; i < 4; ++i) top[i] = vertex(to_centre + m * (position(base[i]) - c));
    return finish(base, top);
  }

  // A straight tube of `segments` boxes from face f along its normal (turned first to the
  // direction of `to`) whose last face is centred on `to`; returns the last extrusion.
  Extrusion tube(int f, const Vec3& to, int segments) {
    const Vec3 c = centre(f);
    const Vec3 d = (to - c).normalized();
    const Eigen::Matrix3d turn =
        Eigen::Quaterniond::FromTwoVectors(normal(f), d).toRotationMatrix();
    const double step = (to - c).norm() / segments;
    Extrusion e = extrude(f, c + step * d, turn);
    for (int s = 1; s < segments; ++s)
      e = extrude(e.top, c + (s + 1) * step * d, Eigen::Matrix3d::Identity());
    return e;
  }

  // Face f turned about the axis through `pivot` along `axis` by `angle` (an arc segment).
  Extrusion rotate(int f, const Vec3& pivot, const Vec3& axis, double angle) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    return extrude(f, pivot + r * (centre(f) - pivot), r);
  }

  // Face f extruded by `length` along its normal onto the rectangle ± hu·u ± hv·v centred on
  // centre(f) + length·n. The rectangle's corners go to the base's corners in the same cyclic
  // order, turned so that each is nearest in direction to its base corner (a base face of any
  // shape, a trapezoid included, gets a box without a twist).
  Extrusion flare(int f, double length, const Vec3& u, const Vec3& v, double hu, double hv) {
    const Quad base = quads_[static_cast<std::size_t>(f)];
    const Vec3 c = centre(f);
    const Vec3 n = normal(f);
    const Vec3 to = c + length * n;
    std::array<Vec3, 4> rect = {-hu * u - hv * v, hu * u - hv * v, hu * u + hv * v,
                                -hu * u + hv * v};
    if (u.cross(v).dot(n) < 0) std::swap(rect[1], rect[3]);  // counter-clockwise about n
    int best = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int shift = 0; shift < 4; ++shift) {
      double cost = 0.0;
      for (std::size_t i = 0; i < 4; ++i) {
        const Vec3 a = (position(base[i]) - c).normalized();
        const Vec3 b = rect[(i + static_cast<std::size_t>(shift)) % 4].normalized();
        cost += (a - b).squaredNorm();
      }
      if (cost < best_cost) {
        best_cost = cost;
        best = shift;
      }
    }
    std::array<Vec3, 4> top{};
    for (std::size_t i = 0; i < 4; ++i)
      top[i] = to + rect[(i + static_cast<std::size_t>(best)) % 4];
    return extrude_to(f, top);
  }

  // Face f extruded onto the given corners (in the base's order).
  Extrusion extrude_to(int f, const std::array<Vec3, 4>& corners) {
    const Quad base = quads_[static_cast<std::size_t>(f)];
    live_[static_cast<std::size_t>(f)] = false;
    Quad top{};
    for (std::size_t i = 0; i < 4; ++i) top[i] = vertex(corners[i]);
    return finish(base, top);
  }

  Vec3 centre(int f) const {
    Vec3 c = Vec3::Zero();
    for (std::int32_t v : quads_[static_cast<std::size_t>(f)]) c += position(v);
    return c / 4.0;
  }
  Vec3 normal(int f) const {
    const Quad& q = quads_[static_cast<std::size_t>(f)];
    const Vec3 n = (position(q[2]) - position(q[0])).cross(position(q[3]) - position(q[1]));
    return n.normalized();
  }
  // Of the four sides, the one whose normal points most along `dir`. Sides are chosen by
  // direction, not by a threshold, so every parameter set takes the same ones and builds the
  // same triangulation.
  int most(const std::array<int, 4>& sides, const Vec3& dir) const {
    int best = sides[0];
    for (int s : sides) {
      if (normal(s).dot(dir) > normal(best).dot(dir)) best = s;
    }
    return best;
  }
  // The largest distance from face f's centre to its corners.
  double radius(int f) const {
    double r = 0.0;
    for (std::int32_t v : quads_[static_cast<std::size_t>(f)])
      r = std::max(r, (position(v) - centre(f)).norm());
    return r;
  }
  // Half the length of face f's first edge.
  double half_edge(int f) const {
    const Quad& q = quads_[static_cast<std::size_t>(f)];
    return 0.5 * (position(q[1]) - position(q[0])).norm();
  }

  // Two triangles per live quad, then `levels` of linear 1-to-4 subdivision.
  geo::TriMesh mesh(int levels) const {
    geo::TriMesh m;
    m.positions = positions_;
    for (std::size_t f = 0; f < quads_.size(); ++f) {
      if (!live_[f]) continue;
      const Quad& q = quads_[f];
      m.triangles.push_back({q[0], q[1], q[2]});
      m.triangles.push_back({q[0], q[2], q[3]});
    }
    for (int l = 0; l < levels; ++l) {
      std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> mid;
      auto midpoint = [&](std::int32_t a, std::int32_t b) {
        const auto key = std::minmax(a, b);
        auto [it, inserted] = mid.try_emplace(key, static_cast<std::int32_t>(m.positions.size()));
        if (inserted) {
          m.positions.push_back(0.5 * (m.positions[static_cast<std::size_t>(a)] +
                                       m.positions[static_cast<std::size_t>(b)]));
        }
        return it->second;
      };
      std::vector<std::array<std::int32_t, 3>> next;
      next.reserve(4 * m.triangles.size());
      for (const auto& t : m.triangles) {
        const std::int32_t ab = midpoint(t[0], t[1]);
        const std::int32_t bc = midpoint(t[1], t[2]);
        const std::int32_t ca = midpoint(t[2], t[0]);
        next.push_back({t[0], ab, ca});
        next.push_back({ab, t[1], bc});
        next.push_back({ca, bc, t[2]});
        next.push_back({ab, bc, ca});
      }
      m.triangles = std::move(next);
    }
    return m;
  }

 private:
  Extrusion finish(const Quad& base, const Quad& top) {
    Extrusion e;
    e.top = add(top);
    for (std::size_t i = 0; i < 4; ++i) {
      const std::size_t j = (i + 1) % 4;
      e.sides[i] = add({base[i], base[j], top[j], top[i]});
    }
    return e;
  }
  std::int32_t vertex(const Vec3& p) {
    positions_.push_back(p);
    return static_cast<std::int32_t>(positions_.size() - 1);
  }
  const Vec3& position(std::int32_t v) const { return positions_[static_cast<std::size_t>(v)]; }
  int add(const Quad& q) {
    quads_.push_back(q);
    live_.push_back(true);
    return static_cast<int>(quads_.size() - 1);
  }

  std::vector<Vec3> positions_;
  std::vector<Quad> quads_;
  std::vector<bool> live_;
};

constexpr double kRimDepth = 0.04;       // radial depth of the rims
constexpr double kGapClearance = 0.015;  // between a rim's open ends and the tube through them
constexpr double kHeadLength = 0.15;     // head tube
constexpr double kStemRise = 0.04;       // head tube top to the bar's axis
constexpr double kStemLength = 0.08;
constexpr double kGripLength = 0.12;
constexpr double kGripScale = 1.3;  // grips thicker than the bar
constexpr double kSaddleLength = 0.26;
constexpr double kSaddleWidth = 0.14;
constexpr double kSaddleThickness = 0.05;
constexpr double kPedalWidth = 0.09;   // along x
constexpr double kPedalLength = 0.09;  // along z
constexpr double kPedalThickness = 0.02;
constexpr double kSpindle = 0.045;  // BB face to crank arm, along x
constexpr double kPedalSpindle = 0.02;
constexpr double kCollar = 0.008;
// The built cranks lean this far from vertical (10°). The bike is static and its cranks are not:
// a foot going round the crank circle passes where the built pedals are. Measured with the
// riding motion (ride_motion_test): vertical cranks let the ankle graze the upper pedal (7.8 mm
// deep), 20° lets the ball of the foot graze it (2.3 mm), 10° neither.
constexpr double kCrankTilt = 0.17;  // a short box that squares or grows a section

// The hub box at the end of a tube (the fork or the stay), centred on `hub`, and from its most
// downward face a spoke straight down and the rim's foot, whose bottom face lies on the floor.
BoxTree::Extrusion wheel_foot(BoxTree* t, const BoxTree::Extrusion& tube, const Vec3& hub,
                              double tube_m) {
  const Vec3 axis = t->normal(tube.top);
  const BoxTree::Extrusion box =
      t->extrude(tube.top, hub + 0.5 * tube_m * axis, Eigen::Matrix3d::Identity());
  int down = box.top;
  for (int s : box.sides) {
    if (t->normal(s).y() < t->normal(down).y()) down = s;
  }
  const Vec3 c = t->centre(down);
  const BoxTree::Extrusion spoke = t->tube(down, Vec3(c.x(), kRimDepth, c.z()), 3);
  return t->extrude(spoke.top, Vec3(c.x(), 0.0, c.z()), Eigen::Matrix3d::Identity());
}

// The rim of a wheel with its hub at `hub` and its spoke's end face `f` on the floor: two arcs
// about the axle (+X) from the spoke's sides, up to the gap around the angle `gap_angle`
// (radians in the y-z plane, 0 = +Z, π/2 = up) through which the frame's tube (of corner
// radius `tube_radius`, radial: it ends at the hub) passes. The rim's end faces stand off the
// radial line by their own half size, so the gap is measured at the rim's inner radius with
// both and kGapClearance.
// Each arc has a fixed number of boxes (`forward_steps` for the one from the foot's front,
// `backward_steps` for the other), so the triangulation does not depend on the parameters.
void rim(BoxTree* t, const BoxTree::Extrusion& foot, const Vec3& hub, double gap_angle,
         double tube_radius, int forward_steps, int backward_steps) {
  const double inner = hub.y() - kRimDepth;
  const double bottom = -std::numbers::pi / 2;
  // The foot's sides facing +Z and −Z start the two arcs.
  for (const double dir : {1.0, -1.0}) {  // +Z: the angle grows (bottom → front → up)
    const int side = t->most(foot.sides, dir * Vec3::UnitZ());
    const double gap_half = (tube_radius + t->radius(side) + kGapClearance) / inner;
    // The arc runs from the bottom to the gap's near edge on its side.
    double end = gap_angle - dir * gap_half;
    while (dir * (end - bottom) <= 0) end += dir * 2 * std::numbers::pi;
    while (dir * (end - bottom) > 2 * std::numbers::pi) end -= dir * 2 * std::numbers::pi;
    const double span = std::abs(end - bottom);
    const int steps = dir > 0 ? forward_steps : backward_steps;
    int f = side;
    // A turn about +X by θ takes the angle α to α − θ.
    for (int s = 0; s < steps; ++s) f = t->rotate(f, hub, Vec3::UnitX(), -dir * span / steps).top;
  }
}

}  // namespace

Status BikeParams::validate() const {
  const std::array<double, 11> lengths = {
      wheel_radius_m,    bb_drop_m,        chainstay_m, front_centre_m,
      saddle_height_m,   saddle_setback_m, reach_m,     handlebar_height_m,
      handlebar_width_m, crank_length_m,   tube_m};
  for (double v : lengths) {
    if (!std::isfinite(v)) return invalid_argument("bike lengths must be finite");
  }
  if (wheel_radius_m < 0.15 || wheel_radius_m > 0.5)
    return invalid_argument("wheel_radius_m must lie within [0.15, 0.5]");
  if (tube_m < 0.01 || tube_m > 0.08)
    return invalid_argument("tube_m must lie within [0.01, 0.08]");
  if (bb_drop_m < -0.1 || bb_drop_m > 0.12)
    return invalid_argument("bb_drop_m must lie within [-0.1, 0.12]");
  const double bb_y = wheel_radius_m - bb_drop_m;
  if (crank_length_m < 0.08 || bb_y - crank_length_m - kPedalThickness < 0.03) {
    return invalid_argument("crank_length_m must be at least 0.08 and the pedals clear the floor");
  }
  if (chainstay_m < wheel_radius_m + 0.04 + tube_m)
    return invalid_argument("chainstay_m too short: the rear wheel would hit the crank");
  if (front_centre_m < wheel_radius_m + crank_length_m + 0.03)
    return invalid_argument("front_centre_m too short: the front wheel would hit the pedal");
  if (saddle_height_m - bb_y < 0.3)
    return invalid_argument("the saddle must be at least 0.3 m above the crank");
  if (saddle_setback_m < -0.1 || saddle_setback_m > 0.25)
    return invalid_argument("saddle_setback_m must lie within [-0.1, 0.25]");
  if (handlebar_height_m - bb_y < 0.3)
    return invalid_argument("the handlebar must be at least 0.3 m above the crank");
  if (reach_m < 0.2 || reach_m > front_centre_m)
    return invalid_argument("reach_m must lie within [0.2, front_centre_m]");
  if (handlebar_width_m < 0.3 || handlebar_width_m > 0.9)
    return invalid_argument("handlebar_width_m must lie within [0.3, 0.9]");
  return {};
}

Result<Bike> make_bike(const BikeParams& p, const BikeTemplate& tmpl) {
  HOI_RETURN_IF_ERROR(p.validate());
  if (tmpl.resolution < 0 || tmpl.resolution > 2)
    return invalid_argument("bike template resolution must be in 0..2");
  const double t = p.tube_m;
  const double r = p.wheel_radius_m;
  const Vec3 bb(0.0, r - p.bb_drop_m, 0.0);
  const Vec3 rear_hub(0.0, r, -p.chainstay_m);
  const Vec3 front_hub(0.0, r, p.front_centre_m);
  const Vec3 bar(0.0, p.handlebar_height_m, p.reach_m);
  const Vec3 head_top = bar - Vec3(0.0, kStemRise, kStemLength);
  // The head tube and the fork on one line from the front hub, as with a fork without rake.
  const Vec3 axis = (head_top - front_hub).normalized();
  if (axis.y() < 0.5) return invalid_argument("the handlebar is too far forward of the front hub");
  const Vec3 head_bottom = head_top - kHeadLength * axis;
  if ((head_bottom - front_hub).norm() < r + 0.06) {
    return invalid_argument(
        "the handlebar is too low for the front wheel: the head tube would meet the tyre");
  }
  const Vec3 x = Vec3::UnitX();
  const Vec3 back = axis.cross(x);  // e1 of the head box: back and down

  BoxTree tree;
  Bike bike;
  BikeLandmarks& lm = bike.landmarks;
  const std::array<int, 6> head =
      tree.box(head_bottom, {x, back, axis}, Vec3(0.6 * t, 0.6 * t, 0.6 * t));
  // Head tube, stem, bar clamp; the bars and grips along ±X.
  const BoxTree::Extrusion head_tube = tree.tube(head[4], head_top, 2);
  const int stem_face = tree.most(head_tube.sides, Vec3::UnitZ());  // the side facing forward
  // The stem ends in the bar clamp, a box centred on the bar's axis.
  const Vec3 stem_dir = (bar - tree.centre(stem_face)).normalized();
  const BoxTree::Extrusion stem = tree.tube(stem_face, bar - 0.5 * t * stem_dir, 1);
  const BoxTree::Extrusion clamp =
      tree.extrude(stem.top, bar + 0.5 * t * stem_dir, Eigen::Matrix3d::Identity());
  for (const double side : {1.0, -1.0}) {
    const int s = tree.most(clamp.sides, side * x);
    const double half_w = 0.5 * p.handlebar_width_m;
    // A square bar (squared onto the axes from the clamp's side), then the grip: a collar
    // grown by kGripScale and the grip's length, centred on half the bar's width.
    const BoxTree::Extrusion root =
        tree.flare(s, kCollar, Vec3::UnitY(), Vec3::UnitZ(), 0.5 * t, 0.5 * t);
    const BoxTree::Extrusion bar_tube = tree.tube(
        root.top, Vec3(side * (half_w - 0.5 * kGripLength - kCollar), bar.y(), bar.z()), 3);
    const double g = 0.5 * kGripScale * t;
    const BoxTree::Extrusion collar =
        tree.flare(bar_tube.top, kCollar, Vec3::UnitY(), Vec3::UnitZ(), g, g);
    const Vec3 gc = tree.centre(collar.top);
    const BoxTree::Extrusion grip =
        tree.extrude(collar.top, gc + side * kGripLength * x, Eigen::Matrix3d::Identity());
    (side > 0 ? lm.left_grip : lm.right_grip) = 0.5 * (gc + tree.centre(grip.top));
    lm.grip_radius_m = g;
  }
  // Fork to the front hub, the spoke down to the floor, the rim.
  const Vec3 fork_axis = (front_hub - head_bottom).normalized();
  const BoxTree::Extrusion fork = tree.tube(head[5], front_hub - 0.5 * t * fork_axis, 4);
  const double fork_radius = tree.radius(fork.top);
  const BoxTree::Extrusion front_foot = wheel_foot(&tree, fork, front_hub, t);
  const Vec3 fork_dir = head_bottom - front_hub;
  rim(&tree, front_foot, front_hub, std::atan2(fork_dir.y(), fork_dir.z()), fork_radius, 14, 12);
  // Down tube to the bottom-bracket box, turned to face backwards (its far face: the
  // chainstay; its sides: the seat tube above, the spindles at ±X).
  const BoxTree::Extrusion down =
      tree.tube(head[2], bb + 0.5 * t * (head_bottom - bb).normalized(), 5);
  const BoxTree::Extrusion bb_box = tree.extrude(
      down.top, bb - 0.5 * t * Vec3::UnitZ(),
      Eigen::Quaterniond::FromTwoVectors(tree.normal(down.top), -Vec3::UnitZ()).toRotationMatrix());
  // Chainstay to the rear hub, spoke, rim.
  const Vec3 stay_axis = (rear_hub - tree.centre(bb_box.top)).normalized();
  const BoxTree::Extrusion stay = tree.tube(bb_box.top, rear_hub - 0.5 * t * stay_axis, 5);
  const double stay_radius = tree.radius(stay.top);
  const BoxTree::Extrusion rear_foot = wheel_foot(&tree, stay, rear_hub, t);
  const Vec3 stay_dir = bb - rear_hub;
  rim(&tree, rear_foot, rear_hub, std::atan2(stay_dir.y(), stay_dir.z()), stay_radius, 6, 20);
  // Seat tube and seatpost to under the saddle; the saddle flared onto its footprint.
  const Vec3 saddle_bottom(0.0, p.saddle_height_m - kSaddleThickness, -p.saddle_setback_m);
  {
    const BoxTree::Extrusion seat =
        tree.tube(tree.most(bb_box.sides, Vec3::UnitY()), saddle_bottom, 6);
    const BoxTree::Extrusion saddle =
        tree.flare(seat.top, kSaddleThickness, Vec3::UnitX(), Vec3::UnitZ(), 0.5 * kSaddleWidth,
                   0.5 * kSaddleLength);
    lm.saddle_top = tree.centre(saddle.top);
  }
  // Spindle out along ±X, the crank arm (right down, left up, leaning kCrankTilt) with an end
  // box whose outer
  // side is centred on the pedal axis, the pedal spindle and the pedal.
  {
    const int left_face = tree.most(bb_box.sides, x);
    const int right_face = tree.most(bb_box.sides, -x);
    for (const double side : {1.0, -1.0}) {
      const int s = side > 0 ? left_face : right_face;
      const Vec3 c = tree.centre(s);
      lm.crank_centre = Vec3(0.0, c.y(), c.z());
      // The BB box's side is a trapezoid (the box turns); the spindle squares it onto the
      // axes, so the arm and the pedal are axis-aligned.
      const BoxTree::Extrusion collar =
          tree.flare(s, kSpindle, Vec3::UnitY(), Vec3::UnitZ(), 0.5 * t, 0.5 * t);
      const BoxTree::Extrusion spindle = tree.extrude(
          collar.top, tree.centre(collar.top) + t * side * x, Eigen::Matrix3d::Identity());
      // The arm leans kCrankTilt from vertical (left up and back, right down and forward).
      const double up = side > 0 ? 1.0 : -1.0;
      const Vec3 u = up * Vec3(0.0, std::cos(kCrankTilt), -std::sin(kCrankTilt));
      const int arm_face = tree.most(spindle.sides, up * Vec3::UnitY());
      const Vec3 ac = tree.centre(arm_face);
      const Vec3 axle = Vec3(ac.x(), c.y(), c.z()) + p.crank_length_m * u;  // the pedal's axis
      const BoxTree::Extrusion arm = tree.tube(arm_face, axle - 0.5 * t * u, 2);
      const BoxTree::Extrusion end =
          tree.extrude(arm.top, axle + 0.5 * t * u, Eigen::Matrix3d::Identity());
      const int out_face = tree.most(end.sides, side * x);
      const Vec3 oc = tree.centre(out_face);
      const BoxTree::Extrusion ps =
          tree.extrude(out_face, oc + kPedalSpindle * side * x, Eigen::Matrix3d::Identity());
      // The pedal: flared from the spindle's end onto its section (y thickness, z length),
      // then the platform's width.
      const BoxTree::Extrusion taper = tree.flare(ps.top, kCollar, Vec3::UnitY(), Vec3::UnitZ(),
                                                  0.5 * kPedalThickness, 0.5 * kPedalLength);
      const BoxTree::Extrusion pedal = tree.extrude(
          taper.top, tree.centre(taper.top) + kPedalWidth * side * x, Eigen::Matrix3d::Identity());
      const Vec3 centre = 0.5 * (tree.centre(taper.top) + tree.centre(pedal.top));
      (side > 0 ? lm.left_pedal : lm.right_pedal) = centre + Vec3(0, 0.5 * kPedalThickness, 0);
      lm.pedal_x_m = std::abs(centre.x());
      lm.pedal_top_m = 0.5 * kPedalThickness;
      lm.crank_length_m = std::hypot(centre.y() - c.y(), centre.z() - c.z());
      if (side < 0) lm.right_crank_angle_rad = std::atan2(centre.y() - c.y(), centre.z() - c.z());
    }
  }
  bike.mesh = tree.mesh(tmpl.resolution);
  if (!geo::find_self_intersections(bike.mesh, {.max_reported = 1}).empty()) {
    return invalid_argument(
        "these bike parameters make a self-intersecting surface (a wheel through the frame or "
        "the pedals?)");
  }
  return bike;
}

}  // namespace hoi::assets
