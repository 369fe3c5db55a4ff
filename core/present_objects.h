#pragma once
// Which objects a query could hold, by type and id, looked up in time
// independent of its size: recognition asks it for every object of every
// model (a store may hold a thousand), and a query may hold thousands.

#include <string>
#include <vector>

#include "core/scene_object.h"

namespace sightline::core {

class PresentObjects {
 public:
  // Refers to `objects`, which must outlive it.
  explicit PresentObjects(const std::vector<ObjectObservation>& objects);
  explicit PresentObjects(std::vector<ObjectObservation>&&) = delete;

  // Whether an input object can be the model object of this type and id:
  // of the type, and of the id unless either has none.
  bool Has(const std::string& type, const std::string& id) const;

 private:
  std::vector<const ObjectObservation*> sorted_;  // by type, then id ("" first)
};

}  // namespace sightline::core
