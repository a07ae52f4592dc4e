#include "core/retarget/preset.h"

namespace hoi::retarget {

std::string preset_names() {
  std::string out;
  for (const Preset& p : kPresets) out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

Result<Preset> find_preset(std::string_view name) {
  for (const Preset& p : kPresets) {
    if (p.name == name) return p;
  }
  return invalid_argument("unknown preset '" + std::string(name) + "' (" + preset_names() + ")");
}

Status apply_preset(std::string_view name, RetargetOptions* options) {
  HOI_ASSIGN_OR_RETURN(const Preset p, find_preset(name));
  options->weights = p.weights;
  options->floor_contacts = p.floor_contacts;
  return Status();
}

}  // namespace hoi::retarget
