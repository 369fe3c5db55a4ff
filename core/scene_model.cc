#include "core/scene_model.h"

#include <algorithm>
#include <functional>

namespace sightline::core {

int SceneModel::TreeHeight() const {
  std::function<int(int)> height = [&](int ism) {
    int h = 1;
    for (const IsmMember& m : isms[ism].members) {
      if (m.is_sub_scene()) h = std::max(h, 1 + height(m.sub_ism));
    }
    return h;
  };
  return isms.empty() ? 0 : height(0);
}

long long SceneModel::StoredRelationCount() const {
  long long count = 0;
  for (const Ism& ism : isms) {
    for (const IsmMember& m : ism.members) count += static_cast<long long>(m.relations.size());
  }
  return count;
}

}  // namespace sightline::core
