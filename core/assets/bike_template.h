#pragma once
/// \file
/// A parametric bicycle whose triangulation depends only on the template (the subdivision
/// level), never on the shape parameters: two bikes made from one template share connectivity,
/// so they are an exact I1/I2 pair with a known correspondence (vertex i ↔ vertex i), like the
/// chair template.
///
/// Construction: the bike is a tree of hexahedral boxes, each extruded from a face of its
/// parent (the way a modeller extrudes faces): a head box at the bottom of the head tube is the
/// root; from it the head tube, stem and handlebar with its grips; the fork to the front hub;
/// the down tube to the bottom-bracket box, and from that the chainstay to the rear hub, the
/// seat tube and seatpost to the saddle, and the spindles, crank arms and pedals. Each wheel is
/// a hub, one spoke down to the rim at the floor, and the rim as two arcs of boxes turned about
/// the axle, open where the stay or the fork passes through the wheel's plane. A tree of boxes
/// glued face to face is a ball, so the surface is closed and genus 0 (χ = 2) for every
/// parameter set; it is checked for self-intersection on the result. The frame has no top tube
/// (a step-through frame): a real frame's triangle is a loop, which the template avoids and the
/// real bikes get from the genus-0 cleanup.
///
/// Frame: the object frame of DESIGN.md — origin on the floor below the crank centre, +Y up,
/// +Z the bike's front (the rider faces +Z), +X the rider's left; the wheels stand on y = 0
/// (the bottom of each rim is a face in the floor plane).

#include "core/common/conventions.h"
#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::assets {

/// Shape parameters; every length in metres, every position horizontal or above the floor. The
/// defaults fit the 1.75 m SMPL body of the riding motion (knee bent about 25° at the bottom of
/// the pedal stroke).
struct BikeParams {
  double wheel_radius_m = 0.34;      ///< outer radius of both wheels
  double bb_drop_m = 0.07;           ///< crank centre below the hubs
  double chainstay_m = 0.42;         ///< rear hub behind the crank centre
  double front_centre_m = 0.60;      ///< front hub in front of the crank centre
  double saddle_height_m = 0.86;     ///< top of the saddle above the floor
  double saddle_setback_m = 0.08;    ///< saddle centre behind the crank centre
  double reach_m = 0.45;             ///< grip centres in front of the crank centre
  double handlebar_height_m = 0.94;  ///< grip centres above the floor
  double handlebar_width_m = 0.58;   ///< grip centre to grip centre
  double crank_length_m = 0.17;      ///< crank axis to pedal axis
  double tube_m = 0.035;             ///< side of the square frame tubes

  /// Positivity and that the parts fit (the pedals clear the floor, the saddle and the
  /// handlebar are above the crank, the frame clears the wheels).
  Status validate() const;
};

/// What fixes the triangulation.
struct BikeTemplate {
  /// Linear subdivision levels of the box faces (each splits every triangle in four):
  /// 0 gives 472 vertices, 1 gives 1882, 2 gives 7522.
  int resolution = 1;
};

/// Where a rider touches a made bike (object frame), measured on its boxes.
struct BikeLandmarks {
  Vec3 saddle_top = Vec3::Zero();  ///< centre of the saddle's top face
  Vec3 left_grip = Vec3::Zero();   ///< centre of each grip (on the bar's axis)
  Vec3 right_grip = Vec3::Zero();
  double grip_radius_m = 0.0;        ///< half the grip's side
  Vec3 crank_centre = Vec3::Zero();  ///< on the bike's mid-plane (x = 0)
  /// Centre of each pedal's top face with the cranks as built (right crank down and 10° forward,
  /// left up and 10° back).
  Vec3 left_pedal = Vec3::Zero();
  Vec3 right_pedal = Vec3::Zero();
  double crank_length_m = 0.0;
  /// The right crank's angle as built, in the y-z plane (0 = +Z, π/2 = up).
  double right_crank_angle_rad = 0.0;
  double pedal_x_m = 0.0;    ///< |x| of the pedals' centres
  double pedal_top_m = 0.0;  ///< a pedal's top above its axis (half its thickness)
};

struct Bike {
  geo::TriMesh mesh;
  BikeLandmarks landmarks;
};

/// Builds the bike. Fails with invalid_argument for inconsistent parameters, including any set
/// whose surface would intersect itself (checked on the result).
Result<Bike> make_bike(const BikeParams& params, const BikeTemplate& tmpl = {});

}  // namespace hoi::assets
