#include "core/present_objects.h"

namespace sightline::core {

PresentObjects::PresentObjects(const std::vector<ObjectObservation>& objects) {
  for (const ObjectObservation& o : objects) {
    types_.insert(o.type);
    if (o.id.empty())
      types_any_id_.insert(o.type);
    else
      type_ids_.emplace(o.type, o.id);
  }
}

bool PresentObjects::Has(const std::string& type, const std::string& id) const {
  if (id.empty()) return types_.count(type) > 0;
  return types_any_id_.count(type) > 0 || type_ids_.count({type, id}) > 0;
}

}  // namespace sightline::core
