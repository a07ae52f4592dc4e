#pragma once
/// \file
/// The Retargeter's options (core/retarget/retargeter.h describes the energies they weigh):
/// the weights of Eq. 3, the smoothness form, the contact rules, posture, raw-surface contacts
/// and penetration, and the Levenberg–Marquardt solver's settings. validate() says what is out
/// of range; Retargeter::create refuses such options.

#include <cstdint>

#include "core/common/status.h"
#include "core/retarget/posture.h"

namespace hoi::retarget {

/// λp, λd, λθ, λb of Eq. 3.
struct EnergyWeights {
  double position = 1.3;
  double direction = 1.0;
  double smoothness = 0.9;
  double balance = 1.5;
};
/// The paper's values.
inline constexpr EnergyWeights kChairWeights{1.3, 1.0, 0.9, 1.5};
inline constexpr EnergyWeights kBikeWeights{1.5, 0.9, 0.8, 0.8};
inline constexpr EnergyWeights kHandGlassWeights{2.5, 1.2, 1.0, 0.0};
/// The named presets (object kinds) are in core/retarget/preset.h.

enum class SmoothnessForm : std::uint8_t { kFollowPerson, kPaper };

/// Levenberg–Marquardt (TinySolver's algorithm: Marquardt's diagonal scaling, Nielsen's
/// damping update). The iteration count is RetargetOptions::max_iterations.
struct LmOptions {
  double initial_damping = 1e-4;  ///< μ at each frame's start (warm starts are near the optimum)
  int max_attempts = 12;          ///< damping increases per iteration before giving up
  double gradient_tolerance = 1e-10;  ///< stop at |Jᵀr|∞ below this
  double cost_tolerance = 1e-16;      ///< stop at ½Σr² below this
  double relative_decrease_tolerance =
      1e-9;                      ///< stop when a step lowers the cost by less (relative)
  double step_tolerance = 1e-9;  ///< stop when |δ| is below this
  double min_diagonal = 1e-6;    ///< JᵀJ's diagonal clamped into [min, max] for the scaling
  double max_diagonal = 1e32;

  Status validate() const;
};

struct RetargetOptions {
  EnergyWeights weights = kChairWeights;
  double end_effector_weight = 10.0;  ///< α for end effectors and contact joints (Eq. 4)
  double other_weight = 0.8;          ///< α otherwise
  /// A joint closer than this to the object surface I1 (or the floor) is in contact, metres.
  /// 0.12 m catches a seated pelvis (the hip joints sit ~9 cm above the seat) and ankles on
  /// the floor.
  double contact_distance_m = 0.12;
  bool floor_contacts = true;  ///< the floor y = 0 counts as a contact surface
  double follow = 1.0;         ///< w of Eq. 2; 1 turns the follower off
  SmoothnessForm smoothness = SmoothnessForm::kFollowPerson;
  double limit_weight = 10.0;
  double root_translation_smoothness = 1.0;  ///< Eθ weight of the root's translation per metre
  /// Eb is one term against one Ep term per joint; taken at face value, λb = 1.5 cannot hold
  /// the CoM over the support (in our leaning-pillar test it stayed 12 cm outside). Eb is
  /// therefore scaled by the frame's summed Ep weight Σ λp·α times this stiffness, which
  /// makes it the near-constraint the paper describes ("keep the avatar's CoM inside its
  /// support polygon"); λb keeps its role as the relative weight between presets.
  double balance_stiffness = 50.0;
  /// Unit of length inside Ep and Eb: residuals are (metres / length_unit_m), so at the
  /// default a 1 cm position error weighs like a 0.1 rad direction error. The paper does not
  /// state its units; in metres Ed (unit vectors) outweighs Ep and a seated avatar stops
  /// centimetres above a lower seat.
  double length_unit_m = 0.1;
  int max_iterations = 12;
  LmOptions lm;
  /// Input whose root lies farther than this from the object's origin is rejected, metres.
  double max_distance_m = 100.0;
  /// Where joints that touch nothing go (core/retarget/posture.h): they ride with the nearest
  /// contact-driven joints instead of following f_M, which fades with distance from the object.
  PostureOptions posture;
  /// Contacts on the raw surfaces (maps with distance fields, map.proto DistanceGrid): a joint
  /// in contact with the object keeps the person's distance to the raw source as its distance
  /// to the raw target, instead of its distance to the map's surface I2 — measured at the
  /// corresponding surface points (the I1 contact point and its I2 image), not to the nearest
  /// raw surface.
  bool raw_contacts = true;
  /// No penetration: every joint and points along each role bone (at 1/3 and 2/3) are held
  /// outside the raw target by a one-sided penalty of this weight (per sample, in Ep's units:
  /// 100 against a contact joint's λp·α = 13). 0 turns it off. Each sample's margin is the
  /// person's own clearance from the raw source at that point, at least penetration_radius_m
  /// and at most its bone capsule's radius: capsule_radius_fraction × the bone's rest length,
  /// capped at capsule_radius_max_m (a joint's capsule is its role bone's, a role without a
  /// bone takes its child bones' largest, other joints penetration_radius_m). So a free thigh
  /// that cleared the old seat's front edge by 4 cm clears the new one by 4 cm, and flesh
  /// the person pressed against the object may be as close. A joint in contact, and its bone,
  /// keeps outside, or as far inside as the person was up to penetration_radius_m (a graze the
  /// fields cannot resolve; the person's own pose then meets every margin where the map is the
  /// identity): its distance is the contact rule's. Between, by the contact strength.
  /// Without a raw source field the margin is penetration_radius_m.
  double penetration_weight = 100.0;
  double penetration_radius_m = 0.005;
  double capsule_radius_fraction = 0.15;
  double capsule_radius_max_m = 0.06;

  Status validate() const;
};

}  // namespace hoi::retarget
