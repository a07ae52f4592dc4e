#pragma once
/// \file
/// The object kinds a pair can be, and what each sets in the retarget options: the paper's
/// energy weights per scenario (Kim et al. 2016, Sec. 5) and whether the floor is a contact
/// and support surface (not for a hand on a glass: the person stands, the hand holds). The
/// one table that room.yaml, the admin RPC and hoi-retarget check names against.

#include <array>
#include <string>
#include <string_view>

#include "core/common/status.h"
#include "core/retarget/retargeter.h"

namespace hoi::retarget {

struct Preset {
  std::string_view name;
  EnergyWeights weights;
  bool floor_contacts;  ///< RetargetOptions::floor_contacts
};

inline constexpr std::array<Preset, 3> kPresets = {{
    {"chair", kChairWeights, true},
    {"bike", kBikeWeights, true},
    {"hand-glass", kHandGlassWeights, false},
}};

/// The preset named `name`; invalid_argument naming the known ones otherwise.
Result<Preset> find_preset(std::string_view name);
/// "chair, bike, hand-glass": for messages.
std::string preset_names();
/// Sets `options` weights and floor_contacts from the preset named `name`.
Status apply_preset(std::string_view name, RetargetOptions* options);

}  // namespace hoi::retarget
