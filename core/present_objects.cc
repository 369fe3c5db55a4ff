#include "core/present_objects.h"

#include <algorithm>
#include <tuple>

namespace sightline::core {
namespace {

bool Before(const ObjectObservation* a, const ObjectObservation* b) {
  return std::tie(a->type, a->id) < std::tie(b->type, b->id);
}

}  // namespace

PresentObjects::PresentObjects(const std::vector<ObjectObservation>& objects) {
  sorted_.reserve(objects.size());
  for (const ObjectObservation& o : objects) sorted_.push_back(&o);
  std::sort(sorted_.begin(), sorted_.end(), Before);
}

bool PresentObjects::Has(const std::string& type, const std::string& id) const {
  // The first of the type has the least id: "" if any of them has none.
  const auto first = std::lower_bound(
      sorted_.begin(), sorted_.end(), type,
      [](const ObjectObservation* o, const std::string& t) { return o->type < t; });
  if (first == sorted_.end() || (*first)->type != type) return false;
  if (id.empty() || (*first)->id.empty()) return true;
  const auto same = std::lower_bound(first, sorted_.end(), id,
                                     [&](const ObjectObservation* o, const std::string& i) {
                                       return std::tie(o->type, o->id) < std::tie(type, i);
                                     });
  return same != sorted_.end() && (*same)->type == type && (*same)->id == id;
}

}  // namespace sightline::core
