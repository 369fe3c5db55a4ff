#include "clients/sim/strategy.h"

namespace sightline::sim {

void NoteBest(ViewRecord& record, const std::vector<v1::SceneInstance>& instances) {
  for (const v1::SceneInstance& instance : instances) {
    if (record.best_category.empty() || instance.confidence() > record.best_confidence) {
      record.best_category = instance.category();
      record.best_confidence = instance.confidence();
    }
  }
}

}  // namespace sightline::sim
