#include "core/retarget/posture.h"

#include <algorithm>
#include <cmath>

namespace hoi::retarget {

Status PostureOptions::validate() const {
  if (!std::isfinite(band_m) || band_m < 0) return invalid_argument("posture band_m must be >= 0");
  if (!std::isfinite(falloff) || falloff < 1)
    return invalid_argument("posture falloff must be >= 1");
  if (!std::isfinite(self_weight) || self_weight <= 0)
    return invalid_argument("posture self_weight must be > 0");
  if (bridge_max_bones < 0 || bridge_max_bones > 32)
    return invalid_argument("posture bridge_max_bones must be 0..32");
  if (!std::isfinite(bridge_direction_weight) || bridge_direction_weight < 0 ||
      bridge_direction_weight > 1) {
    return invalid_argument("posture bridge_direction_weight must lie in [0, 1]");
  }
  return {};
}

PostureModel::PostureModel(const std::vector<int>& parent_role, const std::vector<bool>& present,
                           PostureOptions options)
    : options_(options), parent_(parent_role), present_(present) {
  const std::size_t nr = parent_.size();
  std::vector<int> depth(nr, 0);
  for (std::size_t r = 0; r < nr; ++r) {
    for (int a = parent_[r]; a >= 0; a = parent_[static_cast<std::size_t>(a)]) ++depth[r];
  }
  auto is_ancestor_or_self = [&](int anc, int r) {
    for (int a = r; a >= 0; a = parent_[static_cast<std::size_t>(a)]) {
      if (a == anc) return true;
    }
    return false;
  };
  // A joint's own f_M displacement weighs less than any contact on the skeleton: it counts
  // only when no joint is in contact.
  self_weight_ = options_.self_weight * std::pow(options_.falloff, -static_cast<double>(nr));
  kernel_.assign(nr * nr, 0.0);
  for (std::size_t r = 0; r < nr; ++r) {
    for (std::size_t c = 0; c < nr; ++c) {
      if (!present_[r] || !present_[c]) continue;
      int lca = static_cast<int>(c);
      while (lca >= 0 && !is_ancestor_or_self(lca, static_cast<int>(r)))
        lca = parent_[static_cast<std::size_t>(lca)];
      if (lca < 0) continue;  // different trees
      // Bones between r and c: up from each to their lowest common ancestor.
      std::uint32_t bones = 0, interior = 0;
      for (int a = static_cast<int>(r); a != lca; a = parent_[static_cast<std::size_t>(a)]) {
        bones |= 1u << a;
        if (a != static_cast<int>(r)) interior |= 1u << a;
      }
      for (int a = static_cast<int>(c); a != lca; a = parent_[static_cast<std::size_t>(a)]) {
        bones |= 1u << a;
        if (a != static_cast<int>(c)) interior |= 1u << a;
      }
      if (lca != static_cast<int>(r) && lca != static_cast<int>(c)) interior |= 1u << lca;
      const int count = depth[r] + depth[c] - 2 * depth[static_cast<std::size_t>(lca)];
      kernel_[r * nr + c] = std::pow(options_.falloff, -count);
      if (r < c && count >= 1 && count <= options_.bridge_max_bones) {
        bridges_.push_back({static_cast<int>(r), static_cast<int>(c), bones, interior});
      }
    }
  }
}

double PostureModel::strength(double d, double contact_m) const {
  if (d <= contact_m) return 1.0;
  if (options_.band_m <= 0 || d >= contact_m + options_.band_m) return 0.0;
  return 1.0 - (d - contact_m) / options_.band_m;
}

void PostureModel::bridges(const std::vector<double>& strength,
                           const std::vector<std::uint8_t>& kind, std::vector<double>* anchor,
                           std::vector<double>* direction_weight) const {
  const std::size_t nr = parent_.size();
  for (std::size_t r = 0; r < nr; ++r) {
    (*anchor)[r] = strength[r];
    (*direction_weight)[r] = 1.0;
  }
  if (!options_.enabled) return;
  // Per role: how strongly it is an interior joint / a bone of some bridge.
  for (const Bridge& b : bridges_) {
    const std::uint8_t ka = kind[static_cast<std::size_t>(b.a)],
                       kc = kind[static_cast<std::size_t>(b.c)];
    if (ka == 0 || kc == 0 || ka == kc) continue;  // a bridge joins the object and the floor
    const double s =
        std::min(strength[static_cast<std::size_t>(b.a)], strength[static_cast<std::size_t>(b.c)]);
    if (s <= 0) continue;
    // Adjacent (one bone): the joint on the object yields to the one on the floor — a knee
    // near the seat's front edge above a foot on the floor is where the shank puts it.
    const std::uint32_t yielding = b.interior != 0 ? b.interior : (1u << (ka == 1 ? b.a : b.c));
    for (std::size_t r = 0; r < nr; ++r) {
      if ((yielding & (1u << r)) && kind[r] == 1)
        (*anchor)[r] = std::min((*anchor)[r], strength[r] * (1.0 - s));
      if (b.bones & (1u << r)) {
        (*direction_weight)[r] =
            std::min((*direction_weight)[r], 1.0 - s * (1.0 - options_.bridge_direction_weight));
      }
    }
  }
}

void PostureModel::ride(const std::vector<Vec3>& person, const std::vector<Vec3>& near,
                        const std::vector<double>& anchor, std::vector<Vec3>* target) const {
  const std::size_t nr = parent_.size();
  if (!options_.enabled) {
    for (std::size_t r = 0; r < nr; ++r) (*target)[r] = near[r];
    return;
  }
  for (std::size_t r = 0; r < nr; ++r) {
    if (!present_[r]) {
      (*target)[r] = near[r];
      continue;
    }
    Vec3 sum = self_weight_ * (near[r] - person[r]);
    double wsum = self_weight_;
    for (std::size_t c = 0; c < nr; ++c) {
      const double w = anchor[c] * kernel_[r * nr + c];
      if (w <= 0) continue;
      sum += w * (near[c] - person[c]);
      wsum += w;
    }
    const Vec3 ride = person[r] + sum / wsum;
    (*target)[r] = near[r] + (1.0 - anchor[r]) * (ride - near[r]);
  }
}

}  // namespace hoi::retarget
