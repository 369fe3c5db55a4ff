#include "core/pose_prediction/pose_predictor.h"

#include <algorithm>
#include <random>

#include "core/symmetry.h"

namespace sightline::core {
namespace {

// One edge of a walk down the tree: ISM `ism`, its member `member`.
struct Step {
  int ism = 0;
  int member = 0;
};

// Uniform in [0, 1) from the top 53 bits: the same on every standard library,
// unlike std::uniform_real_distribution.
double Uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

size_t UniformIndex(std::mt19937_64& rng, size_t n) {
  return std::min(n - 1, static_cast<size_t>(Uniform(rng) * static_cast<double>(n)));
}

bool IdMatches(const std::string& model_id, const std::string& found_id) {
  return model_id.empty() || found_id.empty() || model_id == found_id;
}

bool IsFound(const SceneObject& object, const std::vector<ObjectObservation>& found) {
  return std::any_of(found.begin(), found.end(), [&](const ObjectObservation& o) {
    return o.type == object.type && IdMatches(object.id, o.id);
  });
}

int Depth(const SceneModel& model, int ism) {
  int depth = 0;
  for (int i = model.isms[ism].parent; i >= 0; i = model.isms[i].parent) ++depth;
  return depth;
}

// The walk from the root to the shallowest ISM holding `object` as a leaf
// (search.md §1.4, shortest path); empty if no ISM does.
std::vector<Step> ShortestPath(const SceneModel& model, int object) {
  int best_ism = -1;
  int best_member = -1;
  int best_depth = 0;
  for (int i = 0; i < static_cast<int>(model.isms.size()); ++i) {
    const std::vector<IsmMember>& members = model.isms[i].members;
    for (int m = 0; m < static_cast<int>(members.size()); ++m) {
      if (members[m].is_sub_scene() || members[m].object != object) continue;
      if (members[m].relations.empty()) continue;
      const int depth = Depth(model, i);
      if (best_ism < 0 || depth < best_depth) {
        best_ism = i;
        best_member = m;
        best_depth = depth;
      }
    }
  }
  if (best_ism < 0) return {};
  std::vector<Step> path{{best_ism, best_member}};
  for (int child = best_ism; model.isms[child].parent >= 0; child = model.isms[child].parent) {
    const int parent = model.isms[child].parent;
    const std::vector<IsmMember>& members = model.isms[parent].members;
    const auto it = std::find_if(members.begin(), members.end(),
                                 [&](const IsmMember& m) { return m.sub_ism == child; });
    if (it == members.end() || it->relations.empty()) return {};
    path.push_back({parent, static_cast<int>(it - members.begin())});
  }
  std::reverse(path.begin(), path.end());
  return path;
}

// A sub-instance's reference pose fixes its orientation when a matched
// object does: a non-symmetric one, or the anchor that turns a symmetric
// reference. Found only from symmetric objects, its spin is arbitrary.
bool OrientationKnown(const SceneModel& model, const Ism& ism, const SceneInstance& instance) {
  auto matched = [&](int object) {
    return std::any_of(instance.matched.begin(), instance.matched.end(),
                       [&](const MatchedObject& m) { return m.model_object == object; });
  };
  for (const MatchedObject& m : instance.matched)
    if (model.objects[m.model_object].symmetry.symmetry == Symmetry::kNone) return true;
  return ism.anchor_object >= 0 && matched(ism.anchor_object) && matched(ism.reference_object);
}

// Where the walks along one path start: frames of the reference of the
// path's first ISM. Every observed non-symmetric leaf of that ISM (the
// reference itself among them) places the frame through one of its
// demonstrated relations, drawn anew for every walk: one object seen with a
// flipped orientation (markers are prone to it) then misleads only its
// share of the walks, and the start spreads as demonstrated. A symmetric
// reference is fixed by its anchor when both were observed; seen without
// it, the placed frames are snapped onto it.
class WalkStart {
 public:
  WalkStart(const SceneModel& model, const SceneInstance& root, const std::vector<Step>& path,
            const std::vector<ObjectObservation>& found) {
    const SceneInstance* instance = &root;
    const SceneInstance* start = &root;
    for (size_t i = 1; i < path.size(); ++i) {
      const Ism& ism = model.isms[path[i].ism];
      const auto it = std::find_if(instance->sub_instances.begin(), instance->sub_instances.end(),
                                   [&](const SceneInstance& s) { return s.ism == ism.name; });
      if (it == instance->sub_instances.end()) break;
      instance = &*it;
      if (OrientationKnown(model, ism, *instance)) {
        start = instance;
        first_ = i;
      }
    }
    fixed_ = start->reference_pose;
    const Ism& ism = model.isms[path[first_].ism];
    auto observed = [&](int object) -> const Eigen::Isometry3d* {
      for (const MatchedObject& m : start->matched)
        if (m.model_object == object && m.input_index >= 0 &&
            m.input_index < static_cast<int>(found.size()))
          return &found[m.input_index].pose;
      return nullptr;
    };
    const ObjectSymmetry& symmetry = model.objects[ism.reference_object].symmetry;
    reference_symmetry_ = symmetry;
    if (symmetry.symmetry != Symmetry::kNone) reference_ = observed(ism.reference_object);
    if (reference_ != nullptr) {
      if (ism.anchor_object >= 0) {
        if (const Eigen::Isometry3d* anchor = observed(ism.anchor_object)) {
          if (auto frame = AnchoredFrame(*reference_, symmetry, anchor->translation())) {
            fixed_ = *frame;
            reference_ = nullptr;
            return;
          }
        }
      }
    }
    for (const IsmMember& member : ism.members) {
      if (member.is_sub_scene() || member.relations.empty() ||
          model.objects[member.object].symmetry.symmetry != Symmetry::kNone)
        continue;
      if (const Eigen::Isometry3d* pose = observed(member.object))
        placers_.push_back({pose, &member.relations});
    }
  }

  size_t first_edge() const { return first_; }

  Eigen::Isometry3d Draw(std::mt19937_64& rng) const {
    if (placers_.empty()) return fixed_;
    const Placer& placer = placers_[UniformIndex(rng, placers_.size())];
    const std::vector<Eigen::Isometry3d>& relations = *placer.relations;
    Eigen::Isometry3d frame =
        *placer.pose * relations[UniformIndex(rng, relations.size())].inverse(Eigen::Isometry);
    return reference_ != nullptr ? SnapToObject(frame, *reference_, reference_symmetry_) : frame;
  }

 private:
  struct Placer {
    const Eigen::Isometry3d* pose;
    const std::vector<Eigen::Isometry3d>* relations;
  };
  size_t first_ = 0;
  Eigen::Isometry3d fixed_;
  const Eigen::Isometry3d* reference_ = nullptr;  // a symmetric one to snap onto
  ObjectSymmetry reference_symmetry_;
  std::vector<Placer> placers_;
};

// n shares of `total` that differ by at most one, larger shares first.
int Share(int total, int n, int i) { return total / n + (i < total % n ? 1 : 0); }

struct Missing {
  int object = 0;
  std::vector<Step> path;
};

}  // namespace

std::vector<PredictedPose> PredictPoses(const std::vector<PredictionSource>& sources,
                                        const std::vector<ObjectObservation>& found,
                                        const PredictionOptions& options,
                                        PredictionSummary* summary) {
  // What each source could predict; sources with nothing to predict drop out.
  std::vector<std::vector<Missing>> missing(sources.size());
  std::vector<int> eligible;
  double total_confidence = 0.0;
  for (size_t s = 0; s < sources.size(); ++s) {
    const PredictionSource& source = sources[s];
    if (source.model == nullptr || !(source.instance.confidence > 0.0)) continue;
    for (int object : source.instance.missing) {
      if (IsFound(source.model->objects[object], found)) continue;
      std::vector<Step> path = ShortestPath(*source.model, object);
      if (!path.empty()) missing[s].push_back({object, std::move(path)});
    }
    if (missing[s].empty()) continue;
    eligible.push_back(static_cast<int>(s));
    total_confidence += source.instance.confidence;
  }
  PredictionSummary counts;
  std::vector<PredictedPose> poses;
  if (eligible.empty() || options.pose_budget <= 0 || options.draws <= 0) {
    if (summary != nullptr) *summary = counts;
    return poses;
  }

  // Roulette wheel over the confidences (search.md §1.3), with replacement.
  std::mt19937_64 rng(options.seed);
  std::vector<int> draws_of(sources.size(), 0);
  for (int d = 0; d < options.draws; ++d) {
    double u = Uniform(rng) * total_confidence;
    int pick = eligible.back();
    for (int s : eligible) {
      u -= sources[s].instance.confidence;
      if (u < 0.0) {
        pick = s;
        break;
      }
    }
    ++draws_of[pick];
  }

  poses.reserve(options.pose_budget);
  int draw = 0;
  for (int s : eligible) {
    if (draws_of[s] == 0) continue;
    const PredictionSource& source = sources[s];
    const SceneModel& model = *source.model;
    int budget = 0;
    for (int k = 0; k < draws_of[s]; ++k)
      budget += Share(options.pose_budget, options.draws, draw++);
    ++counts.instances_drawn;
    for (size_t m = 0; m < missing[s].size(); ++m) {
      const int n = Share(budget, static_cast<int>(missing[s].size()), static_cast<int>(m));
      if (n == 0) continue;
      ++counts.missing_objects;
      const Missing& target = missing[s][m];
      const WalkStart start(model, source.instance, target.path, found);
      const size_t first = start.first_edge();
      const SceneObject& object = model.objects[target.object];
      for (int k = 0; k < n; ++k) {
        Eigen::Isometry3d pose = start.Draw(rng);
        for (size_t i = first; i < target.path.size(); ++i) {
          const std::vector<Eigen::Isometry3d>& relations =
              model.isms[target.path[i].ism].members[target.path[i].member].relations;
          pose = pose * relations[UniformIndex(rng, relations.size())];
        }
        poses.push_back(
            {object.type, object.id, pose, source.instance.confidence, static_cast<int>(s)});
      }
    }
  }
  if (summary != nullptr) *summary = counts;
  return poses;
}

}  // namespace sightline::core
