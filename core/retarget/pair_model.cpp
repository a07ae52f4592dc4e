#include "core/retarget/pair_model.h"

namespace hoi::retarget {

std::shared_ptr<const PairModel> PairModel::create(std::shared_ptr<const map::SpatialMap> map) {
  auto m = std::make_shared<PairModel>();
  m->map = std::move(map);
  if (m->map) {
    const map::MapData& d = m->map->data();
    m->source_surface = geo::TriangleTree(d.inner_source());
    m->target_surface = d.inner_target();
    if (!d.source_field.empty() && !d.target_field.empty()) {
      m->source_field = &d.source_field;
      m->target_field = &d.target_field;
    }
  }
  return m;
}

}  // namespace hoi::retarget
