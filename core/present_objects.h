#pragma once
// Which objects a query could hold, by type and id, looked up in time
// independent of its size: recognition asks it for every object of every
// model (a store may hold a thousand), and a query may hold thousands.

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/scene_object.h"

namespace sightline::core {

class PresentObjects {
 public:
  explicit PresentObjects(const std::vector<ObjectObservation>& objects);

  // Whether an input object can be the model object of this type and id:
  // of the type, and of the id unless either has none.
  bool Has(const std::string& type, const std::string& id) const;

 private:
  std::set<std::pair<std::string, std::string>> type_ids_;
  std::set<std::string> types_;         // of any id
  std::set<std::string> types_any_id_;  // with an input object without an id
};

}  // namespace sightline::core
