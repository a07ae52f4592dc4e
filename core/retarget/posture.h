#pragma once
/// \file
/// Posture: where the joints that touch nothing should go.
///
/// f_M is a harmonic deformation: it moves space near the object and fades with distance from
/// it. Joints in contact (hips on the seat, feet on the floor) are carried to the new object;
/// joints well away from it (spine, head, arms of a seated person) are mapped to almost where
/// they were. Through f_M alone a person sitting on a 12 cm higher seat keeps their head where
/// it was while the hips rise — the torso folds forward — and their feet stay where the
/// thighs' old direction puts them, off the floor.
///
/// A person's free body parts ride with the parts that carry them. So a joint's Ep target is
/// blended between its f_M target and a *ride* target: its own position moved by the
/// displacement of the contact-driven joints nearest to it along the skeleton,
///     ride_r = p_r + Σ_c w_rc (t_c − p_c) / Σ_c w_rc,   w_rc = s_c · β^(−L_rc),
/// with s_c the contact strength of joint c (1 within the contact distance, falling linearly
/// to 0 over `band_m` beyond it), L_rc the number of bones between r and c and β the falloff
/// (8: the nearest contact link dominates; a bike rider's head rides 8:2 with the saddle
/// against the grips). A small weight on r's own f_M displacement keeps the ride continuous
/// when the last contact fades. The final target is t_r = near_r + (1 − s_r)(ride_r − near_r):
/// contact joints keep their contact target, free joints ride.
///
/// Short chains between a contact with the object and one with the floor are *bridges*: a leg
/// from the hips on the seat to the ankle on the floor (2 bones; a longer chain, pelvis to
/// ankle, would take the hips themselves off the seat). The person's own bone directions
/// cannot hold both ends on a different object (a higher seat needs a flatter thigh), and an
/// interior joint (the knee at the seat's front edge) is not an anchor but where the two ends
/// and the bone lengths put it. On a bridge, Ed's weight drops to `bridge_direction_weight`
/// and interior joints in contact with the object lose their contact strength (Ep weight and
/// target as a free joint); interior floor contacts (the ankle between a knee at the seat's
/// edge and the toes on the floor) keep theirs. On a one-bone bridge (a knee at the seat's edge
/// above an ankle on the floor) the object end yields to the floor end. Chains between two
/// contacts with the object (pelvis, hips and knees all on a seat) are not bridges: they all
/// rest on it. Long chains are not bridges either: hands on armrests must not unbend the
/// torso, which keeps the person's own world directions.
///
/// Identity in, identity out: on the identity map every displacement is zero and every target
/// is the person's joint; Ed always aims at the person's own directions.
///
/// Thread safety: the model is immutable after construction; `bridges` and `ride` write only
/// their outputs.

#include <cstdint>
#include <vector>

#include "core/common/conventions.h"
#include "core/common/status.h"

namespace hoi::retarget {

struct PostureOptions {
  bool enabled = true;
  /// Beyond the contact distance, over this many metres, a joint's contact strength falls
  /// from 1 to 0 (a joint leaving the seat hands its target over smoothly).
  double band_m = 0.06;
  /// β: the weight of a contact c for joint r falls by this factor per bone between them.
  double falloff = 8.0;
  /// Weight of a joint's own f_M displacement in its ride, relative to a contact one bone away
  /// divided by β^max_bones (keeps the ride continuous when no joint is in contact).
  double self_weight = 1e-4;
  /// A chain of at most this many bones between two contact joints is a bridge.
  int bridge_max_bones = 2;
  /// Ed's weight on a bridge's bones, relative to 1.
  double bridge_direction_weight = 0.1;

  Status validate() const;
};

class PostureModel {
 public:
  PostureModel() = default;
  /// `parent_role[r]`: the role hierarchy (-1 for the root); `present[r]` false for roles
  /// the skeleton lacks. At most 32 roles.
  PostureModel(const std::vector<int>& parent_role, const std::vector<bool>& present,
               PostureOptions options);

  /// Contact strength of a joint at distance d from the nearest contact surface, for the
  /// contact distance `contact_m`: 1 at d ≤ contact_m, 0 at d ≥ contact_m + band_m.
  double strength(double d, double contact_m) const;

  /// One frame, first half: `strength[r]` the contact strength of each role (see strength());
  /// writes `anchor[r]`, the strength left after bridges (interior joints lose it), and
  /// `direction_weight[r]`, Ed's weight factor for the bone parent_role(r) → r. Allocates nothing.
  /// `kind[r]`: 0 none, 1 the object, 2 the floor.
  void bridges(const std::vector<double>& strength, const std::vector<std::uint8_t>& kind,
               std::vector<double>* anchor, std::vector<double>* direction_weight) const;

  /// Second half: `person[r]` the person's joint, `near[r]` its f_M / contact target; writes
  /// `target[r]`, Ep's target. Allocates nothing.
  void ride(const std::vector<Vec3>& person, const std::vector<Vec3>& near,
            const std::vector<double>& anchor, std::vector<Vec3>* target) const;

  const PostureOptions& options() const { return options_; }

 private:
  PostureOptions options_;
  std::vector<int> parent_;
  std::vector<bool> present_;
  std::vector<double> kernel_;  // nr × nr: β^(−L_rc), 0 across absent roles
  double self_weight_ = 0.0;    // a joint's own f_M displacement in its ride
  struct Bridge {
    int a, c;                // the two end roles
    std::uint32_t bones;     // bit r: the bone parent_role(r) → r lies on the path
    std::uint32_t interior;  // bit r: role r lies strictly inside the path
  };
  std::vector<Bridge> bridges_;  // every pair of roles at most bridge_max_bones apart
};

}  // namespace hoi::retarget
