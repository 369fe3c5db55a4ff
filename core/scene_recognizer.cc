#include "core/scene_recognizer.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <tuple>

#include "core/point_grid.h"
#include "core/relation_merge.h"
#include "core/symmetry.h"
#include "core/tolerance.h"
#include "core/voting_space.h"

namespace sightline::core {
namespace {

constexpr double kPoseEpsilon = 1e-5;  // pose equality (ism.md §10)
constexpr double kWeightEpsilon = 1e-9;
// The least voting bin (metres): finer bins only cost hashing.
constexpr double kLeastBin = 0.01;

bool SamePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).cwiseAbs().maxCoeff() < kPoseEpsilon &&
         (a.linear() - b.linear()).cwiseAbs().maxCoeff() < kPoseEpsilon;
}

// A coordinate of `t` (in a reference frame of symmetry `frame`) that
// every turn of the frame the reference cannot show keeps: for an
// asymmetric frame x, y or z (`axis`); for an axial one the distance from
// the axis (0) or the height along it (1); for a sphere the distance.
double Key(const ObjectSymmetry& frame, int axis, const Eigen::Vector3d& t) {
  switch (frame.symmetry) {
    case Symmetry::kAxial:
      return axis == 1 ? frame.axis.dot(t) : (t - frame.axis.dot(t) * frame.axis).norm();
    case Symmetry::kSpherical:
      return t.norm();
    case Symmetry::kNone:
      break;
  }
  return t[axis];
}

// The key along which the relations spread most, so a window of the
// tolerance around an offset holds the fewest of them.
int WidestKey(const ObjectSymmetry& frame, const std::vector<Eigen::Isometry3d>& relations) {
  const int keys = frame.symmetry == Symmetry::kNone    ? 3
                   : frame.symmetry == Symmetry::kAxial ? 2
                                                        : 1;
  int widest = 0;
  double widest_spread = -1.0;
  for (int axis = 0; axis < keys; ++axis) {
    double low = std::numeric_limits<double>::infinity();
    double high = -low;
    for (const Eigen::Isometry3d& r : relations) {
      low = std::min(low, Key(frame, axis, r.translation()));
      high = std::max(high, Key(frame, axis, r.translation()));
    }
    if (high - low > widest_spread) {
      widest = axis;
      widest_spread = high - low;
    }
  }
  return widest;
}

using detail::Turnable;

Turnable Split(const ObjectSymmetry& frame, const Eigen::Vector3d& t) {
  Turnable split;
  Eigen::Vector3d away = t;
  if (frame.symmetry == Symmetry::kAxial) {
    split.height = frame.axis.dot(t);
    away = t - split.height * frame.axis;
  }
  split.distance = away.norm();
  if (split.distance > 1e-12) split.direction = away / split.distance;
  return split;
}

double Distance2(const Turnable& a, const Turnable& b) {
  const double dh = a.height - b.height;
  const double dd = a.distance - b.distance;
  return dh * dh + dd * dd;
}

// The turn the frame cannot show that takes `from` to where `to` lies, as
// Rodrigues' formula holds it (unit axis, cosine, sine): the support test
// applies it to a vector or compares a turned rotation without forming its
// matrix, which cost more than the rest of the test.
struct FrameTurn {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double cos = 1.0;
  double sin = 0.0;

  Eigen::Vector3d operator*(const Eigen::Vector3d& v) const {
    return cos * v + sin * axis.cross(v) + (1.0 - cos) * axis.dot(v) * axis;
  }
  // trace((turn * rotation)^T observed), summed column by column.
  double Agreement(const Eigen::Matrix3d& rotation, const Eigen::Matrix3d& observed) const {
    Eigen::Vector3d crossed = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) crossed += rotation.col(j).cross(observed.col(j));
    return cos * rotation.cwiseProduct(observed).sum() + sin * axis.dot(crossed) +
           (1.0 - cos) * (rotation.transpose() * axis).dot(observed.transpose() * axis);
  }
};

// trace((turn * R)^T observed) for turns about one axis, with what
// depends only on the observed rotation worked out once: per relation two
// sums of nine products and one dot product remain.
struct AxialAgreement {
  Eigen::Matrix3d observed;
  Eigen::Matrix3d crossed;        // column j: observed.col(j) x axis
  Eigen::Vector3d axis_observed;  // observed^T * axis

  AxialAgreement(const Eigen::Vector3d& axis, const Eigen::Matrix3d& observed)
      : observed(observed), axis_observed(observed.transpose() * axis) {
    for (int j = 0; j < 3; ++j) crossed.col(j) = observed.col(j).cross(axis);
  }
  // `axis_in_rotation`: rotation^T * axis.
  double operator()(const FrameTurn& turn, const Eigen::Matrix3d& rotation,
                    const Eigen::Vector3d& axis_in_rotation) const {
    return turn.cos * rotation.cwiseProduct(observed).sum() +
           turn.sin * rotation.cwiseProduct(crossed).sum() +
           (1.0 - turn.cos) * axis_in_rotation.dot(axis_observed);
  }
};

FrameTurn Turn(const ObjectSymmetry& frame, const Turnable& from, const Turnable& to) {
  FrameTurn turn;
  if (from.direction.isZero() || to.direction.isZero()) return turn;
  turn.cos = from.direction.dot(to.direction);
  const Eigen::Vector3d cross = from.direction.cross(to.direction);
  if (frame.symmetry == Symmetry::kAxial) {
    turn.axis = frame.axis;
    turn.sin = frame.axis.dot(cross);
    return turn;
  }
  // A sphere turns about the normal of the two directions (about any axis
  // across them when they are opposite).
  turn.sin = cross.norm();
  turn.axis = turn.sin > 1e-12 ? Eigen::Vector3d(cross / turn.sin)
                               : Eigen::Vector3d(from.direction.unitOrthogonal());
  return turn;
}

// The median over `relations` (sorted by `key`, which no two relations
// differ in by more than their distance) of the distance to the nearest
// other one, and of the angle between their orientations. `distance2` is
// the squared distance of two relations by index.
template <typename Distance2Of>
std::pair<double, double> NearestSpread(const std::vector<Eigen::Isometry3d>& relations,
                                        const std::vector<double>& key,
                                        const Distance2Of& distance2) {
  const int n = static_cast<int>(relations.size());
  if (n < 2) return {0.0, 0.0};
  std::vector<double> distances(n), angles(n);
  for (int i = 0; i < n; ++i) {
    double best = std::numeric_limits<double>::infinity();
    int nearest = i;
    for (int step : {-1, 1}) {
      for (int j = i + step; j >= 0 && j < n; j += step) {
        const double gap = key[j] - key[i];
        if (gap * gap >= best) break;
        const double d2 = distance2(i, j);
        if (d2 < best) {
          best = d2;
          nearest = j;
        }
      }
    }
    distances[i] = std::sqrt(best);
    const double trace = (relations[i].linear().transpose() * relations[nearest].linear()).trace();
    angles[i] = std::acos(std::clamp(0.5 * (trace - 1.0), -1.0, 1.0));
  }
  auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  return {median(distances), median(angles)};
}

bool IdMatches(const std::string& model_id, const std::string& input_id) {
  return model_id.empty() || input_id.empty() || model_id == input_id;
}

// The least credited leaf slots a result must explain to reach
// `confidence`, the mean over objects of the share of each object's slots
// explained (credits may be fractions): the objects with the most slots are
// the cheapest to leave unexplained.
double LeastSlotsFor(const std::map<int, int>& slots_of_object, double confidence) {
  std::vector<int> slots;
  int total = 0;
  for (const auto& [object, count] : slots_of_object) {
    slots.push_back(count);
    total += count;
  }
  std::sort(slots.begin(), slots.end(), std::greater<>());
  double budget = (1.0 - confidence) * static_cast<double>(slots.size());
  double left_out = 0.0;
  for (int count : slots) {
    if (budget <= 0.0) break;
    const double share = std::min(1.0, budget);
    left_out += share * count;
    budget -= share;
  }
  return std::max(0.0, total - left_out);
}

}  // namespace

namespace {

// A relation of a member of an axial frame that fits where the member
// is, turned about the axis by `angle`: the member's distance from the
// axis, the position band there, and its credit.
struct TurnFit {
  double angle = 0.0;
  double cos = 1.0;  // of the angle
  double sin = 0.0;
  double radius = 0.0;
  ToleranceBand band;
  double credit = 0.0;
};
// What a support test reports besides the credit.
struct SupportQuery {
  // Every fitting relation, instead of stopping at the first with full credit.
  std::vector<TurnFit>* turns = nullptr;
  // The fitting relation nearest in position (index), likewise.
  int* nearest = nullptr;
  // The relation the credit is that of.
  TurnFit* accepted = nullptr;
  // The orientation error of the hypothesis's frame as a share of one
  // observed object's.
  double frame_share = 1.0;
};

}  // namespace

// An object recognition works with: an input object or a recognized
// sub-scene standing in for its reference object.
struct WorkItem {
  Eigen::Isometry3d pose;
  double weight = 1.0;
  int input_index = -1;  // for input objects
  int result = -1;       // for sub-scenes: index into the results
  // A sub-scene found only from symmetric objects: its spin is arbitrary, so
  // only its position and axis can be compared.
  bool spin_free = false;
};

struct IsmResult {
  int ism = 0;
  bool spin_free = false;
  Eigen::Isometry3d pose;
  double weight = 0.0;          // leaf slots explained, each by its credit
  std::vector<int> assignment;  // work item per member, -1 if none
  std::vector<double> credit;   // per member: how well its relation fits, (0, 1]
};

SceneRecognizer::SceneRecognizer(SceneModel model, bool judging) : model_(std::move(model)) {
  const int n_isms = static_cast<int>(model_.isms.size());
  isms_.resize(n_isms);
  // Children come after their parents, so walking backwards collects subtrees.
  for (int i = n_isms - 1; i >= 0; --i) {
    const Ism& ism = model_.isms[i];
    CompiledIsm& compiled = isms_[i];
    compiled.reference_symmetry = model_.objects[ism.reference_object].symmetry;
    std::set<int> subtree;
    for (size_t m = 0; m < ism.members.size(); ++m) {
      const IsmMember& source = ism.members[m];
      Member member;
      member.object = source.object;
      member.sub_ism = source.sub_ism;
      member.object_symmetry = model_.objects[source.object].symmetry;
      if (source.is_sub_scene()) {
        // A sub-scene whose reference is symmetric has its frame spun by
        // where its other objects lie; comparing that spin here would check
        // relations between those objects and this ISM's reference that the
        // topology does not hold (and reject arrangements it should accept),
        // so only what the reference object itself shows is compared. The
        // spin still serves to vote: it is usually near enough to find
        // hypotheses, which are then judged without it.
        member.compare = member.object_symmetry;
        const CompiledIsm& child = isms_[source.sub_ism];
        subtree.insert(child.subtree_objects.begin(), child.subtree_objects.end());
        for (const auto& [object, slots] : child.slots_of_object)
          compiled.slots_of_object[object] += slots;
      } else {
        member.compare = model_.objects[source.object].symmetry;
        subtree.insert(source.object);
        ++compiled.slots_of_object[source.object];
      }
      if (source.object == ism.reference_object && !source.is_sub_scene()) {
        compiled.self_member = static_cast<int>(m);
      }
      member.casts_votes =
          source.is_sub_scene() ||
          (!IsSymmetric(member.compare) &&
           !(static_cast<int>(m) == compiled.self_member && source.object == ism.reference_object &&
             IsSymmetric(compiled.reference_symmetry)));
      member.needs_own_vote = member.casts_votes && !IsSymmetric(member.compare);

      std::vector<Eigen::Isometry3d> relations = MergeRelations(
          source.relations,
          RelationMergeRadius(model_.parameters, judging, source.relations.size()), member.compare);
      member.frame = compiled.reference_symmetry;
      member.key_axis = WidestKey(member.frame, relations);
      std::sort(relations.begin(), relations.end(), [&](const auto& a, const auto& b) {
        return Key(member.frame, member.key_axis, a.translation()) <
               Key(member.frame, member.key_axis, b.translation());
      });
      for (const Eigen::Isometry3d& r : relations) {
        member.T_ref_member.push_back(r);
        member.T_member_ref.push_back(r.inverse(Eigen::Isometry));
        member.key.push_back(Key(member.frame, member.key_axis, r.translation()));
        if (IsSymmetric(member.frame))
          member.turnable.push_back(Split(member.frame, r.translation()));
        member.axis_in_ref.push_back(r.linear() * member.object_symmetry.axis);
        if (member.frame.symmetry == Symmetry::kAxial)
          member.frame_axis_in_member.push_back(r.linear().transpose() * member.frame.axis);
      }
      if (!relations.empty()) {
        member.min_distance = std::numeric_limits<double>::infinity();
        for (const Eigen::Isometry3d& r : relations) {
          member.min_distance = std::min(member.min_distance, r.translation().norm());
          member.max_distance = std::max(member.max_distance, r.translation().norm());
        }
      }
      std::tie(member.spread, member.spread_angle) =
          NearestSpread(member.T_ref_member, member.key, [&](int i, int j) {
            return IsSymmetric(member.frame) ? Distance2(member.turnable[i], member.turnable[j])
                                             : (member.T_ref_member[i].translation() -
                                                member.T_ref_member[j].translation())
                                                   .squaredNorm();
          });
      member.index = n_members_++;
      compiled.members.push_back(std::move(member));
    }
    compiled.subtree_objects.assign(subtree.begin(), subtree.end());
  }
}

// The state of one Recognize call.
class SceneRecognizer::Evaluation {
 public:
  Evaluation(const SceneRecognizer& recognizer, const std::vector<ObjectObservation>& objects,
             const RecognitionParameters& parameters, bool graded, bool single_best,
             double least_root_weight)
      : recognizer_(recognizer),
        single_best_(single_best),
        least_root_weight_(least_root_weight),
        objects_(objects),
        tolerances_(parameters, graded),
        graded_(graded),
        fixed_bin_(parameters.bin_size) {
    for (size_t i = 0; i < objects.size(); ++i) {
      items_.push_back({objects[i].pose, 1.0, static_cast<int>(i), -1});
    }
    used_.assign(items_.size(), 0);
    angle_edges_.resize(recognizer.n_members_);
    for (const CompiledIsm& ism : recognizer.isms_) {
      for (const Member& m : ism.members) {
        const ToleranceBand band = tolerances_.Angle(m.spread_angle);
        angle_edges_[m.index] = {band, std::cos(band.inner), std::cos(band.outer)};
      }
    }
  }

  // Recognizes every ISM bottom-up; returns the root's results.
  std::vector<int> Run() {
    const auto& isms = recognizer_.isms_;
    std::vector<std::vector<int>> results_of(isms.size());
    for (int i = static_cast<int>(isms.size()) - 1; i >= 0; --i) {
      results_of[i] = RecognizeIsm(i, results_of);
      if (recognizer_.model_.isms[i].parent >= 0) {
        for (int r : results_of[i]) {
          item_of_result_[r] = static_cast<int>(items_.size());
          items_.push_back({results_[r].pose, results_[r].weight, -1, r, results_[r].spin_free});
        }
        used_.resize(items_.size(), 0);
      }
    }
    return results_of.empty() ? std::vector<int>{} : results_of[0];
  }

  const IsmResult& result(int r) const { return results_[r]; }
  long long work() const { return work_; }

  const WorkItem& item(int i) const { return items_[i]; }

 private:
  // Where a vote puts the reference, and how to work out its whole pose
  // (PoseOf): thousands of objects cast millions of votes, and few of them
  // become hypotheses.
  struct Vote {
    Eigen::Vector3d position;
    int member;
    int item;
    // Into the member's T_member_ref; -1 - k for the k-th of `Scratch::posed`.
    int relation;
    bool spin_free = false;
  };

  // The largest buffers of one ISM's recognition, kept per thread from call
  // to call: allocated afresh, glibc hands them back to the system on free
  // and every call faults their pages in again, which cost the complete
  // topology more than its search (bench/RESULTS.md, "Where the time goes").
  struct Scratch {
    std::vector<Vote> votes;
    std::vector<Eigen::Isometry3d> posed;  // votes not of a relation
    VotingSpace space{1.0};
  };
  Eigen::Isometry3d PoseOf(const CompiledIsm& ism, const Scratch& scratch, const Vote& vote) const {
    return vote.relation >= 0
               ? items_[vote.item].pose * ism.members[vote.member].T_member_ref[vote.relation]
               : scratch.posed[-1 - vote.relation];
  }
  static Scratch& ThreadScratch(double bin_size) {
    // Beyond this a thread gives its buffers back rather than hold them.
    constexpr size_t kMaxKeptVotes = size_t{1} << 20;  // 40 MB
    constexpr size_t kMaxKeptPoses = size_t{1} << 16;  // 8 MB
    thread_local Scratch scratch;
    if (scratch.votes.capacity() > kMaxKeptVotes || scratch.posed.capacity() > kMaxKeptPoses)
      scratch = Scratch{};
    scratch.space.Reset(bin_size);
    return scratch;
  }

  // The candidates of each member of an ISM within the member's reach of a
  // place: beyond its farthest relation and the bin no candidate supports
  // a hypothesis (Supports), so a hypothesis need not look at them, and
  // among thousands of objects of one type (no ids) it looks at the few
  // near it. In the candidates' order.
  class Nearby {
   public:
    Nearby(const CompiledIsm& ism, const std::vector<std::vector<int>>& candidates,
           const std::vector<WorkItem>& items, double bin_size)
        : candidates_(candidates), found_(candidates.size()), near_(candidates.size()) {
      // Fewer candidates are cheaper to test than to look up.
      constexpr size_t kGridFrom = 32;
      for (size_t m = 0; m < candidates.size(); ++m) {
        reach_.push_back(ism.members[m].max_distance + bin_size);
        if (candidates[m].size() < kGridFrom) {
          grids_.emplace_back();
          continue;
        }
        std::vector<Eigen::Vector3d> at;
        for (int c : candidates[m]) at.push_back(items[c].pose.translation());
        grids_.emplace_back(std::in_place, std::move(at), reach_[m]);
      }
    }
    const std::vector<int>& Of(int m, const Eigen::Vector3d& at) {
      if (!grids_[m]) return candidates_[m];
      grids_[m]->Within(at, reach_[m], found_[m]);
      near_[m].clear();
      for (int k : found_[m]) near_[m].push_back(candidates_[m][k]);
      return near_[m];
    }
    const std::vector<int>& All(int m) const { return candidates_[m]; }

   private:
    const std::vector<std::vector<int>>& candidates_;
    std::vector<double> reach_;
    std::vector<std::optional<PointGrid>> grids_;
    std::vector<std::vector<int>> found_, near_;
  };

  std::vector<int> Candidates(const Member& member,
                              const std::vector<std::vector<int>>& results_of) const {
    std::vector<int> candidates;
    if (member.sub_ism >= 0) {
      for (int r : results_of[member.sub_ism]) candidates.push_back(item_of_result_.at(r));
      return candidates;
    }
    const SceneObject& object = recognizer_.model_.objects[member.object];
    for (size_t i = 0; i < objects_.size(); ++i) {
      if (objects_[i].type == object.type && IdMatches(object.id, objects_[i].id)) {
        candidates.push_back(static_cast<int>(i));
      }
    }
    return candidates;
  }

  // How well item `c` is where member `m` would be if the ISM's reference
  // frame were `hypothesis` (ism.md §5.2): the credit of the best fitting
  // demonstrated relation (core/tolerance.h), 0 where none fits. Everything
  // is compared in the reference frame, so each stored relation costs a few
  // multiplications: an orientation's angle to the expected one through
  // trace(R_expected^T R_observed) = 1 + 2 cos(angle), an axis's through a
  // dot product; square roots and angles are worked out only between the
  // edges.
  double Supports(const Member& m, int c, const Eigen::Isometry3d& hypothesis,
                  const SupportQuery& query = {}) const {
    std::vector<TurnFit>* const turns = query.turns;
    int* const best_relation = query.nearest;
    const double frame_share = query.frame_share;
    const Eigen::Isometry3d& pose = items_[c].pose;
    const Eigen::Vector3d offset = pose.translation() - hypothesis.translation();
    ++work_;
    if (m.T_ref_member.empty()) return 0.0;
    const double distance = offset.norm();
    // No outer edge exceeds the bin: most candidates fail here, before
    // their edges are worked out.
    if (distance > m.max_distance + bin_size_ || distance < m.min_distance - bin_size_) return 0.0;
    // The reference's orientation error moves the member by its true
    // distance, which no demonstration put beyond max_distance: an object
    // moved away does not widen its own tolerance.
    ToleranceBand position =
        tolerances_.Position(std::min(distance, m.max_distance), m.spread, frame_share);
    // The voting bins bound what members reach (RecognizeIsm): no edge beyond them.
    position.outer = std::min(position.outer, bin_size_);
    position.inner = std::min(position.inner, position.outer);
    const double radius = position.outer;
    if (distance > m.max_distance + radius || distance < m.min_distance - radius) return 0.0;
    const double outer2 = radius * radius;
    const double inner2 = position.inner * position.inner;
    const AngleEdges& edges = angle_edges_[m.index];
    const ToleranceBand& angle = edges.band;
    const double cos_inner = edges.cos_inner;
    const double cos_outer = edges.cos_outer;
    // The credit of a squared distance, of a cosine and of a trace.
    auto by_distance2 = [&](double d2) {
      return d2 <= inner2 ? 1.0 : position.Credit(std::sqrt(d2));
    };
    auto by_cosine = [&](double cosine) {
      return cosine >= cos_inner ? 1.0 : angle.Credit(std::acos(std::clamp(cosine, -1.0, 1.0)));
    };
    auto by_trace = [&](double trace) { return by_cosine(0.5 * (trace - 1.0)); };
    const bool spin_free = items_[c].spin_free;
    const ObjectSymmetry& compare = spin_free ? m.object_symmetry : m.compare;
    const bool gate = m.needs_own_vote && !spin_free;
    const Eigen::Matrix3d R_ref_world = hypothesis.linear().transpose();
    const Eigen::Vector3d local = R_ref_world * offset;
    // No key differs more than the distance, turned or not.
    const double key = Key(m.frame, m.key_axis, local);
    auto k = std::lower_bound(m.key.begin(), m.key.end(), key - radius) - m.key.begin();
    const auto end = std::upper_bound(m.key.begin() + k, m.key.end(), key + radius) - m.key.begin();
    work_ += end - k;
    if (k == end) return 0.0;
    const Eigen::Matrix3d R_ref_observed = R_ref_world * pose.linear();
    const Eigen::Vector3d axis_observed = R_ref_observed * m.object_symmetry.axis;
    // The member's own vote must land near the hypothesis too; a symmetric
    // member's vote is a circle, which the position test already covers.
    const Eigen::Vector3d vote_offset = pose.linear().transpose() * offset;
    // A symmetric reference cannot show its frame's turn about its axis
    // (or any turn, for a sphere): each relation is compared turned to fit
    // where the member is, so a member is judged by its relation to the
    // reference alone, never through the turn other objects gave the frame.
    const bool turnable = IsSymmetric(m.frame);
    const bool reverse = !turnable && IsSymmetric(compare);
    const Turnable seen = turnable ? Split(m.frame, local) : Turnable{};
    // A turn about the frame's axis keeps that axis, so the axis seen from
    // the member must already be within the tolerance of the relation's:
    // a test of three products before the turn is worked out.
    const bool keeps_axis =
        m.frame.symmetry == Symmetry::kAxial && compare.symmetry == Symmetry::kNone;
    const std::optional<AxialAgreement> about_axis =
        keeps_axis ? std::optional<AxialAgreement>(std::in_place, m.frame.axis, R_ref_observed)
                   : std::nullopt;
    // The credit of relation k (0 where it is beyond the outer edges or
    // cannot beat `to_beat`), and the turn it was compared with.
    const double min_trace = 1.0 + 2.0 * cos_outer;
    FrameTurn turn;
    auto fit_of = [&](long k, double to_beat) {
      const Eigen::Isometry3d& relation = m.T_ref_member[k];
      const double d2 = turnable ? Distance2(m.turnable[k], seen)
                                 : (relation.translation() - local).squaredNorm();
      if (d2 > outer2) return 0.0;
      const double vote2 =
          gate ? (vote_offset + m.T_member_ref[k].translation()).squaredNorm() : 0.0;
      if (vote2 > outer2) return 0.0;
      if (keeps_axis &&
          m.frame_axis_in_member[k].dot(about_axis->axis_observed) <= cos_outer - kWeightEpsilon) {
        return 0.0;
      }
      double credit = std::min(by_distance2(d2), by_distance2(vote2));
      // Only the best credit is asked for: a relation that cannot beat it
      // needs no orientation test.
      if (credit <= to_beat) return 0.0;
      turn = turnable ? Turn(m.frame, m.turnable[k], seen) : FrameTurn{};
      switch (compare.symmetry) {
        case Symmetry::kNone: {
          const double agreement =
              about_axis ? (*about_axis)(turn, relation.linear(), m.frame_axis_in_member[k])
              : turnable ? turn.Agreement(relation.linear(), R_ref_observed)
                         : relation.linear().cwiseProduct(R_ref_observed).sum();
          if (!(agreement > min_trace)) return 0.0;
          credit = std::min(credit, by_trace(agreement));
          break;
        }
        case Symmetry::kAxial: {
          const Eigen::Vector3d& axis = m.axis_in_ref[k];
          const double cosine = (turnable ? turn * axis : axis).dot(axis_observed);
          if (!(cosine > cos_outer)) return 0.0;
          credit = std::min(credit, by_cosine(cosine));
          break;
        }
        case Symmetry::kSpherical:
          break;
      }
      // A symmetric member of an asymmetric reference is also judged the
      // other way round, as it would be if it were the reference: where the
      // reference stands and how it is turned, seen from the member's frame
      // turned to fit. Otherwise turning the reference about the member
      // would cost nothing but the member's position, and which of the two
      // a tree makes the reference would change what it accepts.
      if (reverse) {
        const Eigen::Isometry3d& back = m.T_member_ref[k];
        const Turnable expected = Split(compare, back.translation());
        const Turnable where = Split(compare, -vote_offset);
        const double back2 = Distance2(expected, where);
        if (back2 > outer2) return 0.0;
        const Eigen::Matrix3d R_member_reference = pose.linear().transpose() * hypothesis.linear();
        const double agreement =
            Turn(compare, expected, where).Agreement(back.linear(), R_member_reference);
        if (!(agreement > min_trace)) return 0.0;
        credit = std::min({credit, by_distance2(back2), by_trace(agreement)});
      }
      return credit;
    };
    auto turn_fit = [&](double credit) {
      return TurnFit{
          std::atan2(turn.sin, turn.cos), turn.cos, turn.sin, seen.distance, position, credit};
    };
    const bool collecting = turns != nullptr || best_relation != nullptr;
    double best = 0.0;
    double nearest2 = std::numeric_limits<double>::infinity();
    for (; k < end; ++k) {
      const double credit = fit_of(k, collecting ? 0.0 : best);
      if (credit <= 0.0) continue;
      if (!collecting && credit >= 1.0) {
        if (query.accepted != nullptr) *query.accepted = turn_fit(1.0);
        return 1.0;
      }
      if (turns != nullptr) turns->push_back(turn_fit(credit));
      if (best_relation != nullptr) {
        const double d2 = turnable ? Distance2(m.turnable[k], seen)
                                   : (m.T_ref_member[k].translation() - local).squaredNorm();
        if (d2 < nearest2) {
          nearest2 = d2;
          *best_relation = static_cast<int>(k);
        }
      }
      if (credit > best && query.accepted != nullptr) *query.accepted = turn_fit(credit);
      best = std::max(best, credit);
    }
    return best;
  }

  // The hypothesis turned about its origin to fit the members assigned
  // (each at its best fitting relation; Kabsch's least squares), and the
  // share of one object's orientation error left in that fit; nothing
  // where too few members show the frame, or where no member is far enough
  // for the orientation error to matter beside the position errors.
  std::optional<std::pair<Eigen::Isometry3d, double>> Refitted(
      const CompiledIsm& ism, const Eigen::Isometry3d& hypothesis,
      const std::vector<int>& assignment) const {
    // Each round pairs every member with its nearest relation in the frame
    // fitted so far (as ICP does), so relations of other demonstrations
    // that fit only roughly give way to the one that fits best.
    constexpr int kRounds = 2;
    Eigen::Isometry3d frame = hypothesis;
    int shown = 0;
    for (int round = 0; round < kRounds; ++round) {
      Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
      double farthest = 0.0;
      shown = 0;
      const Eigen::Matrix3d R_ref_world = frame.linear().transpose();
      for (size_t m = 0; m < ism.members.size(); ++m) {
        if (assignment[m] < 0 || static_cast<int>(m) == ism.self_member) continue;
        const Member& member = ism.members[m];
        int k = -1;
        Supports(member, assignment[m], frame, {.nearest = &k});
        if (k < 0) continue;
        const Eigen::Vector3d expected = member.T_ref_member[k].translation();
        const Eigen::Vector3d observed =
            R_ref_world * (items_[assignment[m]].pose.translation() - frame.translation());
        covariance += observed * expected.transpose();
        farthest = std::max(farthest, expected.norm());
        ++shown;
      }
      if (shown < 2 || !tolerances_.OrientationMatters(farthest)) return std::nullopt;
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                                  Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d v = svd.matrixV();
      if ((svd.matrixU() * v.transpose()).determinant() < 0) v.col(2) *= -1;
      frame.linear() = frame.linear() * (svd.matrixU() * v.transpose());
    }
    return std::make_pair(frame, 1.0 / std::sqrt(static_cast<double>(shown)));
  }

  // A reference symmetric about an axis has one spin, however each member
  // alone would turn it to fit: the members are assigned again, each the
  // candidate fitting best at the one turn that explains the most, and a
  // member that fits at no such turn is dropped. Without this, an object
  // moved around the reference at its demonstrated distance fits wherever
  // it is. `first` (the hypothesis's own) stays; `accepted` holds the
  // relation each member was assigned by. Returns the weight, and in
  // `turn` the turn (radians about the axis) taking the demonstrated
  // relations to where the members are.
  double AgreeOnTurn(const CompiledIsm& ism, const Eigen::Isometry3d& hypothesis, int first,
                     Nearby& candidates, double frame_share, const std::vector<TurnFit>& accepted,
                     std::vector<int>& assignment, std::vector<double>& credit, double& turn,
                     const std::function<double(int, int, double)>& contribution) {
    const int n_members = static_cast<int>(ism.members.size());
    // Near the axis a member shows no turn; elsewhere, moved along the
    // chord to another turn, it fits less.
    auto shows_turn = [](const TurnFit& t) { return 2.0 * t.radius > t.band.inner; };
    auto credit_at = [](const TurnFit& t, double cos_turn, double sin_turn) {
      const double chord2 =
          2.0 * t.radius * t.radius * std::max(0.0, 1.0 - (t.cos * cos_turn + t.sin * sin_turn));
      if (chord2 <= t.band.inner * t.band.inner) return t.credit;
      return std::min(t.credit, t.band.Credit(std::sqrt(chord2)));
    };
    // Where the relations the members were assigned by already agree on a
    // turn, that turn keeps every credit: nothing to search.
    for (int m = 0; m < n_members; ++m) {
      if (assignment[m] < 0 || m == first || !shows_turn(accepted[m])) continue;
      bool agree = true;
      for (int o = 0; o < n_members && agree; ++o) {
        if (assignment[o] < 0 || o == first) continue;
        agree = credit_at(accepted[o], accepted[m].cos, accepted[m].sin) >= accepted[o].credit;
      }
      if (agree) {
        turn = accepted[m].angle;
        return WeightOf(ism, assignment, credit, contribution);
      }
    }
    // Per member, every relation of every candidate that fits, turned.
    struct Option {
      int item;
      TurnFit fit;
    };
    std::vector<std::vector<Option>> options(n_members);
    std::vector<double> angles;
    std::vector<bool> turning(n_members, false);
    for (int m = 0; m < n_members; ++m) {
      if (assignment[m] < 0 || m == first) continue;
      turning[m] = true;
      for (int c : candidates.Of(m, hypothesis.translation())) {
        if (c == assignment[first]) continue;
        std::vector<TurnFit> turns;
        Supports(ism.members[m], c, hypothesis, {.turns = &turns, .frame_share = frame_share});
        for (const TurnFit& t : turns) {
          options[m].push_back({c, t});
          if (shows_turn(t)) angles.push_back(t.angle);
        }
      }
    }
    // The assignment at a turn, members in order, each its best unused item.
    std::vector<int> trial(n_members);
    std::vector<double> trial_credit(n_members);
    auto assign_at = [&](double at) {
      const double cos_turn = std::cos(at), sin_turn = std::sin(at);
      ++stamp_;
      used_[assignment[first]] = stamp_;
      double weight = items_[assignment[first]].weight;
      for (int m = 0; m < n_members; ++m) {
        trial[m] = turning[m] ? -1 : assignment[m];
        trial_credit[m] = turning[m] ? 0.0 : credit[m];
        if (!turning[m]) {
          if (m != first && trial[m] >= 0) {
            used_[trial[m]] = stamp_;
            weight += contribution(m, trial[m], credit[m]);
          }
          continue;
        }
        double added = 0.0;
        for (const Option& o : options[m]) {
          if (used_[o.item] == stamp_) continue;
          const double f = shows_turn(o.fit) ? credit_at(o.fit, cos_turn, sin_turn) : o.fit.credit;
          const double gain = f > 0.0 ? contribution(m, o.item, f) : 0.0;
          if (gain > added) {
            added = gain;
            trial[m] = o.item;
            trial_credit[m] = f;
          }
        }
        if (trial[m] >= 0) {
          used_[trial[m]] = stamp_;
          weight += added;
        }
      }
      return weight;
    };
    // Turns closer than this give the same assignment.
    constexpr double kSameTurn = 1e-3;
    std::sort(angles.begin(), angles.end());
    double best_weight = -1.0;
    double best_turn = 0.0;
    for (size_t i = 0; i < angles.size(); ++i) {
      if (i > 0 && angles[i] - angles[i - 1] < kSameTurn) continue;
      const double weight = assign_at(angles[i]);
      if (weight > best_weight + kWeightEpsilon) {
        best_weight = weight;
        best_turn = angles[i];
      }
    }
    const double weight = assign_at(best_turn);
    assignment = trial;
    credit = trial_credit;
    turn = best_turn;
    return weight;
  }

  // The weight of an assignment with these credits.
  double WeightOf(const CompiledIsm& ism, const std::vector<int>& assignment,
                  const std::vector<double>& credit,
                  const std::function<double(int, int, double)>& contribution) const {
    double weight = 0.0;
    for (size_t m = 0; m < ism.members.size(); ++m) {
      if (assignment[m] < 0) continue;
      weight += static_cast<int>(m) == ism.self_member && credit[m] >= 1.0
                    ? items_[assignment[m]].weight
                    : contribution(static_cast<int>(m), assignment[m], credit[m]);
    }
    return weight;
  }

  // A floating guess is one vote's, up to the tolerance off where the
  // members put the reference. Each member found moves it to its nearest
  // vote, a few rounds of averaging, and the mean is kept if every member
  // found still supports it: a missing reference is then predicted where
  // its members agree it stands, not where the first vote of the bin did.
  Eigen::Isometry3d Refined(const CompiledIsm& ism, const IsmResult& result) const {
    constexpr int kRounds = 3;
    const int n_members = static_cast<int>(ism.members.size());
    Eigen::Isometry3d estimate = result.pose;
    for (int round = 0; round < kRounds; ++round) {
      Eigen::Vector3d position = Eigen::Vector3d::Zero();
      Eigen::Matrix3d rotation = Eigen::Matrix3d::Zero();
      int count = 0;
      for (int m = 0; m < n_members; ++m) {
        const int item = result.assignment[m];
        const Member& member = ism.members[m];
        if (item < 0 || !member.needs_own_vote || items_[item].spin_free) continue;
        const Eigen::Isometry3d& pose = items_[item].pose;
        double nearest = std::numeric_limits<double>::infinity();
        size_t chosen = 0;
        for (size_t k = 0; k < member.T_member_ref.size(); ++k) {
          const Eigen::Vector3d at = pose * member.T_member_ref[k].translation();
          const double d = (at - estimate.translation()).squaredNorm();
          if (d < nearest) {
            nearest = d;
            chosen = k;
          }
        }
        if (!std::isfinite(nearest)) continue;
        const Eigen::Isometry3d vote = pose * member.T_member_ref[chosen];
        position += vote.translation();
        rotation += vote.linear();
        ++count;
      }
      if (count < 2) return result.pose;  // one vote is its own mean
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation,
                                                  Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d u = svd.matrixU();
      if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) *= -1;
      estimate.linear() = u * svd.matrixV().transpose();
      estimate.translation() = position / count;
    }
    for (int m = 0; m < n_members; ++m) {
      const int item = result.assignment[m];
      if (item >= 0 && Supports(ism.members[m], item, estimate) < result.credit[m])
        return result.pose;
    }
    return estimate;
  }

  // The voting bin of an ISM: at least the outer edge of every comparison
  // of its members, so a supporting vote lies in a bin next to the
  // hypothesis's (which bounds what a bin can reach); the fixed bin where
  // one is asked for.
  double BinSize(const CompiledIsm& ism) const {
    double bin = std::max(fixed_bin_, kLeastBin);
    // Edges grow with the distance up to the farthest demonstrated one.
    for (const Member& m : ism.members)
      bin = std::max(bin, tolerances_.Position(m.max_distance, m.spread).outer);
    return bin;
  }

  // The candidate for the ISM's reference object that supports the vote's
  // hypothesis, or -1.
  int SupportingReference(const CompiledIsm& ism, const std::vector<int>& references,
                          const Vote& vote, const Eigen::Isometry3d& pose) const {
    for (int c : references) {
      if (c != vote.item && Supports(ism.members[ism.self_member], c, pose) > 0.0) return c;
    }
    return -1;
  }

  std::vector<int> RecognizeIsm(int ism_index, const std::vector<std::vector<int>>& results_of) {
    const CompiledIsm& ism = recognizer_.isms_[ism_index];
    const int n_members = static_cast<int>(ism.members.size());
    std::vector<std::vector<int>> candidates(n_members);
    std::vector<double> best_weight(n_members, 0.0);
    double bound = 0.0;
    for (int m = 0; m < n_members; ++m) {
      candidates[m] = Candidates(ism.members[m], results_of);
      // Heaviest first: the first supporting candidate is then the best one.
      std::stable_sort(candidates[m].begin(), candidates[m].end(),
                       [&](int a, int b) { return items_[a].weight > items_[b].weight; });
      for (int c : candidates[m]) best_weight[m] = std::max(best_weight[m], items_[c].weight);
      bound += best_weight[m];
    }
    // remaining[m]: the most members m.. can still add.
    std::vector<double> remaining(n_members + 1, 0.0);
    for (int m = n_members - 1; m >= 0; --m) remaining[m] = remaining[m + 1] + best_weight[m];

    bin_size_ = BinSize(ism);
    Nearby nearby(ism, candidates, items_, bin_size_);
    Scratch& scratch = ThreadScratch(bin_size_);
    std::vector<Vote>& votes = scratch.votes;
    CastVotes(ism, nearby, scratch);
    VotingSpace& space = scratch.space;
    for (size_t v = 0; v < votes.size(); ++v) space.Add(votes[v].position, static_cast<int>(v));
    const auto& bins = space.Bins();

    // Members that can support a hypothesis in a bin: those that need no
    // vote of their own near it, and the others with a vote in the bin or
    // a neighbour (a supporting vote lies within sqrt(3)/2 bins of it).
    const bool use_masks = n_members <= 64;
    uint64_t always = 0;
    for (int m = 0; m < n_members && use_masks; ++m) {
      if (!ism.members[m].needs_own_vote) always |= uint64_t{1} << m;
    }
    std::vector<uint64_t> own(bins.size(), 0);
    for (size_t b = 0; b < bins.size() && use_masks; ++b) {
      for (int v : bins[b].votes) own[b] |= uint64_t{1} << votes[v].member;
    }
    auto reach_at = [&](const Eigen::Vector3i& index) {
      return use_masks ? always | space.OrAround(index, own) : ~uint64_t{0};
    };
    auto bound_of = [&](uint64_t mask) {
      if (!use_masks) return bound;
      double sum = 0.0;
      for (int m = 0; m < n_members; ++m) {
        if (mask >> m & 1) sum += best_weight[m];
      }
      return sum;
    };
    std::vector<uint64_t> reach(bins.size(), ~uint64_t{0});
    if (use_masks) {
      reach = space.OrOverNeighbours(own);
      for (uint64_t& mask : reach) mask |= always;
    }
    std::vector<double> bin_bound(bins.size());
    for (size_t b = 0; b < bins.size(); ++b) bin_bound[b] = bound_of(reach[b]);
    // A vote a symmetric reference supports is judged at that reference,
    // which may reach members this bin's neighbourhood does not: a bin near
    // a seen reference is bounded by what the reference's own place reaches.
    if (IsSymmetric(ism.reference_symmetry)) {
      for (int c : candidates[ism.self_member]) {
        const Eigen::Vector3i at = space.BinOf(items_[c].pose.translation());
        const double anchored = bound_of(reach_at(at));
        for (int dx = -1; dx <= 1; ++dx) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dz = -1; dz <= 1; ++dz) {
              const int b = space.Find(at + Eigen::Vector3i(dx, dy, dz));
              if (b >= 0) bin_bound[b] = std::max(bin_bound[b], anchored);
            }
          }
        }
      }
    }
    // A floating hypothesis is a vote no seen reference object supports, so
    // the reference never joins it: its bin is bounded without it.
    const uint64_t not_self = use_masks ? ~(uint64_t{1} << ism.self_member) : ~uint64_t{0};
    std::vector<double> floating_bound(bins.size());
    for (size_t b = 0; b < bins.size(); ++b) floating_bound[b] = bound_of(reach[b] & not_self);
    // The root needs only its best result when one instance is asked for:
    // visit the most promising bins first and stop when none can do better.
    std::vector<int> bin_order(bins.size());
    std::iota(bin_order.begin(), bin_order.end(), 0);
    std::vector<int> floating_order = bin_order;
    const bool best_only = ism_index == 0 && single_best_;
    if (best_only) {
      // Among equally promising bins, those holding votes of more members
      // themselves are likelier to hold the answer; finding it early lets
      // the rest be skipped.
      std::vector<double> own_weight(bins.size(), 0.0);
      for (size_t b = 0; b < bins.size() && use_masks; ++b) {
        for (int m = 0; m < n_members; ++m) {
          if ((own[b] | always) >> m & 1) own_weight[b] += best_weight[m];
        }
      }
      auto order_by = [&](const std::vector<double>& bound, std::vector<int>& order) {
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
          if (bound[a] != bound[b]) return bound[a] > bound[b];
          if (own_weight[a] != own_weight[b]) return own_weight[a] > own_weight[b];
          return bins[a].votes.size() > bins[b].votes.size();
        });
      };
      // Floating guesses are bounded without the reference: in their own
      // order the best of them is found early and the rest are cut off.
      order_by(bin_bound, bin_order);
      order_by(floating_bound, floating_order);
    }
    // Root bins that cannot reach the least confidence asked for need no look.
    double best_so_far = best_only ? std::max(0.0, least_root_weight_ - 2 * kWeightEpsilon) : 0.0;

    std::vector<int> produced;
    std::vector<int> assignment(n_members);
    std::vector<double> credit(n_members);
    std::vector<TurnFit> accepted(n_members);
    // Where the reference object was seen, hypotheses stand on it first
    // (anchored); a vote's own guess of where the reference is (floating)
    // is tried only where it can explain more than the best anchored
    // result. A correctly placed subset is explained in full by its seen
    // reference, so only an object off its place or a missing reference
    // needs floating guesses, and objects of another arrangement (another
    // category's scene) no longer make every vote a hypothesis.
    // Per vote: the reference candidate supporting it, -1 for none.
    std::vector<int> support(votes.size(), -2);
    auto supporting = [&](int v) {
      if (support[v] == -2) {
        support[v] = votes[v].member == ism.self_member
                         ? votes[v].item
                         : SupportingReference(ism, nearby.Of(ism.self_member, votes[v].position),
                                               votes[v], PoseOf(ism, scratch, votes[v]));
      }
      return support[v];
    };
    // Fills `assignment` for the hypothesis with the first (heaviest)
    // supporting candidate of each member; stops once it cannot beat `to_beat`.
    // What item c adds to a hypothesis that member m supports with
    // `credit`: a leaf its credit; a sub-scene its slots, the credit
    // charged to the slot of the object standing for it (its reference).
    auto contribution = [&](int m, int c, double credit) {
      const WorkItem& item = items_[c];
      if (ism.members[m].sub_ism < 0 || item.result < 0) return item.weight * credit;
      const IsmResult& sub = results_[item.result];
      const bool reference_found = sub.assignment[recognizer_.isms_[sub.ism].self_member] >= 0;
      return std::max(0.0, item.weight - (reference_found ? 1.0 - credit : 0.0));
    };
    // Fills `assignment` and `credit` for the hypothesis with the best
    // supporting candidate of each member (candidates are heaviest first, so
    // the first with full credit is the best); stops once it cannot beat
    // `to_beat`.
    auto assign_members = [&](const Eigen::Isometry3d& hypothesis, int first, int first_item,
                              uint64_t mask, double hypothesis_bound, double to_beat,
                              double frame_share) {
      ++stamp_;
      std::fill(assignment.begin(), assignment.end(), -1);
      std::fill(credit.begin(), credit.end(), 0.0);
      assignment[first] = first_item;
      credit[first] = 1.0;
      used_[first_item] = stamp_;
      double weight = items_[first_item].weight;
      double reachable = weight + hypothesis_bound - best_weight[first];
      for (int m = 0; m < n_members && reachable > to_beat + kWeightEpsilon; ++m) {
        if (m == first || !(mask >> m & 1)) continue;
        int chosen = -1;
        double chosen_weight = 0.0;
        for (int c : nearby.Of(m, hypothesis.translation())) {
          if (used_[c] == stamp_) continue;
          TurnFit by;
          const double fit = Supports(ism.members[m], c, hypothesis,
                                      {.accepted = &by, .frame_share = frame_share});
          if (fit <= 0.0) continue;
          const double added = contribution(m, c, fit);
          if (chosen < 0 || added > chosen_weight) {
            chosen = c;
            chosen_weight = added;
            credit[m] = fit;
            accepted[m] = by;
          }
          if (fit >= 1.0) break;
        }
        reachable -= best_weight[m] - chosen_weight;
        if (chosen >= 0) {
          assignment[m] = chosen;
          used_[chosen] = stamp_;
          weight += chosen_weight;
        }
      }
      return weight;
    };
    // Fills `assignment` and `credit` for the hypothesis with the best
    // supporting candidate of each member (candidates are heaviest first, so
    // the first with full credit is the best); stops once it cannot beat
    // `to_beat`.
    auto assign = [&](const Eigen::Isometry3d& hypothesis, int first, int first_item, uint64_t mask,
                      double hypothesis_bound, double to_beat) {
      double weight =
          assign_members(hypothesis, first, first_item, mask, hypothesis_bound, to_beat, 1.0);
      if (weight <= to_beat + kWeightEpsilon) return weight;
      // Around a vote's guess of where a missing reference is, members are
      // up to the tolerance off however well placed: in or out.
      if (first != ism.self_member) {
        for (int m = 0; m < n_members; ++m) {
          if (assignment[m] >= 0) credit[m] = 1.0;
        }
        return WeightOf(ism, assignment, credit, contribution);
      }
      const bool axial = ism.reference_symmetry.symmetry == Symmetry::kAxial;
      double turn = 0.0;
      // Judged in or out (learning), each relation stands alone, so a
      // sparser topology accepts all a denser one does.
      if (!graded_) return weight;
      if (axial) {
        weight = AgreeOnTurn(ism, hypothesis, first, nearby, 1.0, accepted, assignment, credit,
                             turn, contribution);
      }
      // Standing on a seen reference, far members carry the error of its
      // orientation times their distance; the members found show the
      // frame's orientation better, so they are judged again in the frame
      // fitted to them, with the orientation error of that fit.
      if (first != ism.self_member || weight <= to_beat + kWeightEpsilon ||
          ism.reference_symmetry.symmetry == Symmetry::kSpherical)
        return weight;
      Eigen::Isometry3d turned = hypothesis;
      if (axial) turned.rotate(Eigen::AngleAxisd(turn, ism.reference_symmetry.axis));
      const auto refit = Refitted(ism, turned, assignment);
      if (!refit) return weight;
      const auto& [frame, share] = *refit;
      weight = assign_members(frame, first, first_item, mask, hypothesis_bound, to_beat, share);
      if (axial && weight > to_beat + kWeightEpsilon) {
        weight = AgreeOnTurn(ism, frame, first, nearby, share, accepted, assignment, credit, turn,
                             contribution);
      }
      return weight;
    };
    double anchored_best = 0.0;
    std::vector<int> snapped;  // reference objects hypotheses of a bin were snapped to
    for (const bool floating : {false, true}) {
      for (int b : floating ? floating_order : bin_order) {
        const double pass_bound = floating ? floating_bound[b] : bin_bound[b];
        if (best_only && pass_bound <= best_so_far + kWeightEpsilon) break;
        if (floating && pass_bound <= anchored_best + kWeightEpsilon) continue;
        IsmResult best;
        best.ism = ism_index;
        bool have_best = false;
        Eigen::Isometry3d previous;
        bool have_previous = false;
        snapped.clear();
        for (int v : bins[b].votes) {
          const Vote& origin = votes[v];
          // What a hypothesis must beat: the bin's best and, at the root of
          // a best-only search, the best of the bins before, as whole bins
          // must: so the answer is the one explaining the most slots.
          constexpr double kNone = -std::numeric_limits<double>::infinity();
          const double to_beat =
              std::max(have_best ? best.weight : kNone, best_only ? best_so_far : kNone);
          // Whether the seen reference supports a vote costs a comparison;
          // ask only where the answer matters. An asymmetric reference
          // stands on the seen one through its own votes alone, and a
          // floating hypothesis whose bound cannot beat what it must, and
          // the best anchored result, is no use either way.
          if (!floating && origin.member != ism.self_member && !IsSymmetric(ism.reference_symmetry))
            continue;
          if (floating && items_[origin.item].weight + pass_bound - best_weight[origin.member] <=
                              std::max(to_beat, anchored_best) + kWeightEpsilon)
            continue;
          const int seen = supporting(v);
          if ((seen >= 0) == floating) continue;
          const Eigen::Isometry3d origin_pose = PoseOf(ism, scratch, origin);
          if (have_previous && SamePose(previous, origin_pose)) continue;
          previous = origin_pose;
          have_previous = true;
          // A vote the seen reference object supports is judged where that
          // object stands, not where the vote guessed it: every member is
          // then compared with the reference itself, as its relation says,
          // so a tree accepts what its relations hold wherever they sit in
          // it, and no ISM lets its members stray up to twice the tolerance
          // around a floating guess (bench/RESULTS.md, issue 17 diagnosis).
          Eigen::Isometry3d hypothesis = origin_pose;
          int first = origin.member;
          int first_item = origin.item;
          uint64_t mask = floating ? reach[b] & not_self : reach[b];
          double hypothesis_bound = pass_bound;
          if (origin.member != ism.self_member && seen >= 0) {
            // An asymmetric reference casts its own vote, judged there.
            if (!IsSymmetric(ism.reference_symmetry)) continue;
            // Members are judged turned to fit about what the reference
            // cannot show, so every vote snapped to the same reference
            // object gives the same assignment: the first stands for all.
            if (std::find(snapped.begin(), snapped.end(), seen) != snapped.end()) continue;
            snapped.push_back(seen);
            hypothesis = SnapToObject(origin_pose, items_[seen].pose, ism.reference_symmetry);
            first = ism.self_member;
            first_item = seen;
            mask = reach_at(space.BinOf(hypothesis.translation()));
            hypothesis_bound = bound_of(mask);
          }
          const double weight =
              assign(hypothesis, first, first_item, mask, hypothesis_bound, to_beat);
          if (weight > 0.0 && (std::isinf(to_beat) || weight > to_beat + kWeightEpsilon)) {
            have_best = true;
            best.pose = hypothesis;
            best.spin_free = origin.spin_free;
            best.weight = weight;
            best.assignment = assignment;
            best.credit = credit;
          }
          if (have_best && best.weight >= pass_bound - kWeightEpsilon)
            break;  // nothing can do better
        }
        if (!have_best || (floating && best.weight <= anchored_best + kWeightEpsilon)) continue;
        // A missing root reference is predicted where the found members
        // agree it stands, not where the first vote of the bin guessed.
        if (floating && ism_index == 0) best.pose = Refined(ism, best);
        best_so_far = std::max(best_so_far, best.weight);
        if (!floating) anchored_best = std::max(anchored_best, best.weight);
        // The hypothesis is one vote's guess of where the reference is; when
        // the reference object itself was found, it is where it was seen.
        // Passing the guess on would let each level of a tree add its
        // tolerance to the next: deep trees (the complete topology's above
        // all) then accepted arrangements whose objects were never
        // demonstrated that way (ism.md §11, question 6).
        if (best.assignment[ism.self_member] >= 0) {
          const Eigen::Isometry3d& seen = items_[best.assignment[ism.self_member]].pose;
          best.pose = IsSymmetric(ism.reference_symmetry)
                          ? SnapToObject(best.pose, seen, ism.reference_symmetry)
                          : seen;
        }
        // One result per distinct pose (ism.md §6.3 c).
        auto same = std::find_if(produced.begin(), produced.end(),
                                 [&](int r) { return SamePose(results_[r].pose, best.pose); });
        if (same != produced.end()) {
          if (best.weight > results_[*same].weight) results_[*same] = std::move(best);
          continue;
        }
        produced.push_back(static_cast<int>(results_.size()));
        results_.push_back(std::move(best));
      }
    }
    return produced;
  }

  // Fills the scratch's votes, and the poses of those not cast through a
  // relation, clearing both first.
  void CastVotes(const CompiledIsm& ism, Nearby& candidates, Scratch& scratch) const {
    std::vector<Vote>& votes = scratch.votes;
    votes.clear();
    scratch.posed.clear();
    auto posed = [&](const Eigen::Isometry3d& pose, int c) {
      scratch.posed.push_back(pose);
      votes.push_back(
          {pose.translation(), ism.self_member, c, -static_cast<int>(scratch.posed.size())});
    };
    for (int m = 0; m < static_cast<int>(ism.members.size()); ++m) {
      const Member& member = ism.members[m];
      if (!member.casts_votes) continue;
      for (int c : candidates.All(m)) {
        if (items_[c].spin_free) continue;
        for (size_t k = 0; k < member.T_member_ref.size(); ++k) {
          votes.push_back(
              {items_[c].pose * member.T_member_ref[k].translation(), m, c, static_cast<int>(k)});
        }
      }
    }
    work_ += static_cast<long long>(votes.size());
    // Nothing with a full orientation voted, but the reference is here and
    // symmetric: each other member, through each of its relations, fixes the
    // reference's spin so that the member lies where that relation says.
    if (votes.empty() && IsSymmetric(ism.reference_symmetry)) {
      const bool spherical = ism.reference_symmetry.symmetry == Symmetry::kSpherical;
      const Eigen::Vector3d axis =
          spherical ? Eigen::Vector3d::UnitZ() : ism.reference_symmetry.axis;
      const Eigen::Vector3d toward = spherical ? Eigen::Vector3d::UnitX() : axis.unitOrthogonal();
      bool members_seen = false;
      for (int m = 0; m < static_cast<int>(ism.members.size()); ++m)
        members_seen |= m != ism.self_member && !candidates.All(m).empty();
      for (int c : candidates.All(ism.self_member)) {
        const size_t before = votes.size();
        // Only a member within its reach of the reference can fix a spin
        // it supports.
        for (int m = 0; m < static_cast<int>(ism.members.size()); ++m) {
          if (m == ism.self_member) continue;
          for (int p : candidates.Of(m, items_[c].pose.translation())) {
            const auto frame =
                AnchoredFrame(items_[c].pose, ism.reference_symmetry, items_[p].pose.translation());
            if (!frame) continue;
            for (const Eigen::Isometry3d& relation : ism.members[m].T_ref_member) {
              const Eigen::Vector3d& t = relation.translation();
              const double azimuth = std::atan2(axis.dot(toward.cross(t)), toward.dot(t));
              posed(*frame * Eigen::AngleAxisd(-azimuth, axis), c);
            }
          }
        }
        // With none near, the reference still stands for itself.
        if (votes.size() == before && members_seen) posed(items_[c].pose, c);
      }
    }
    // Only symmetric objects without their reference are here: they vote
    // with the spin they were seen with, as the original does, so a lone
    // object still counts for its slot.
    if (votes.empty()) {
      for (int m = 0; m < static_cast<int>(ism.members.size()); ++m) {
        for (int c : candidates.All(m)) {
          for (size_t k = 0; k < ism.members[m].T_member_ref.size(); ++k) {
            votes.push_back({items_[c].pose * ism.members[m].T_member_ref[k].translation(), m, c,
                             static_cast<int>(k), /*spin_free=*/true});
          }
        }
      }
    }
  }

  const SceneRecognizer& recognizer_;
  const bool single_best_;
  const double least_root_weight_;
  const std::vector<ObjectObservation>& objects_;
  const Tolerances tolerances_;
  // Per member (Member::index): its orientation band and the band's cosines.
  struct AngleEdges {
    ToleranceBand band;
    double cos_inner = 1.0;
    double cos_outer = 1.0;
  };
  std::vector<AngleEdges> angle_edges_;
  const bool graded_;
  const double fixed_bin_;  // metres; 0 when derived
  double bin_size_ = 0.0;   // of the ISM being recognized: no outer edge exceeds it
  std::vector<WorkItem> items_;
  std::vector<IsmResult> results_;
  std::map<int, int> item_of_result_;
  std::vector<unsigned> used_;
  unsigned stamp_ = 0;
  mutable long long work_ = 0;  // counted in const helpers too
};

std::vector<std::map<int, int>> SceneRecognizer::JudgedSlots(const std::vector<bool>& seen) const {
  std::vector<std::map<int, int>> judged(isms_.size());
  // Children come after their parents: walking backwards, a child's counts
  // are ready when its parent needs them.
  for (int i = static_cast<int>(isms_.size()) - 1; i >= 0; --i) {
    std::map<int, int>& slots = judged[i];
    for (const auto& [object, count] : isms_[i].slots_of_object) slots[object] = 0;
    const bool judges = seen[model_.isms[i].reference_object];
    for (const Member& member : isms_[i].members) {
      if (member.sub_ism >= 0) {
        for (const auto& [object, count] : judged[member.sub_ism]) slots[object] += count;
      } else if (judges) {
        ++slots[member.object];
      }
    }
  }
  return judged;
}

double SceneRecognizer::ConfidenceBound(const PresentObjects& present) const {
  // The objects a confidence is the mean over: the root's subtree.
  if (isms_.empty() || isms_[0].slots_of_object.empty()) return 0.0;
  int present_objects = 0;
  for (const auto& [object, slots] : isms_[0].slots_of_object) {
    present_objects += present.Has(model_.objects[object].type, model_.objects[object].id);
  }
  return static_cast<double>(present_objects) /
         static_cast<double>(isms_[0].slots_of_object.size());
}

std::vector<SceneInstance> SceneRecognizer::Recognize(const std::vector<ObjectObservation>& objects,
                                                      const RecognitionOptions& options) const {
  long long work = 0;
  return Recognize(objects, options, work);
}

std::vector<SceneInstance> SceneRecognizer::Recognize(const std::vector<ObjectObservation>& objects,
                                                      const RecognitionOptions& options,
                                                      long long& work) const {
  if (isms_.empty()) return {};
  const PresentObjects present(objects);
  if (!MayAnswer(present, options.min_confidence)) return {};
  std::vector<bool> seen(model_.objects.size(), false);
  for (size_t o = 0; o < model_.objects.size(); ++o)
    seen[o] = present.Has(model_.objects[o].type, model_.objects[o].id);
  const std::vector<std::map<int, int>> judged = JudgedSlots(seen);
  // A result needs at least these leaf slots to reach min_confidence: an
  // object judged by presence alone costs one.
  std::map<int, int> root_slots = judged[0];
  for (auto& [object, count] : root_slots) count = std::max(count, 1);
  Evaluation evaluation(*this, objects, options.parameters.value_or(model_.parameters),
                        options.graded, options.max_instances == 1,
                        LeastSlotsFor(root_slots, options.min_confidence));
  std::vector<int> roots = evaluation.Run();
  work += evaluation.work();

  // Leaf slots explained per object, each by its credit, through the
  // sub-scenes used: in all ISMs (the best credit), and in those that judge
  // (whose reference object was seen). A sub-scene's credit in its parent
  // is charged to the slot of its reference, as in the search.
  struct Explained {
    std::map<int, double> anywhere;
    std::map<int, double> judged;
  };
  std::function<void(int, double, Explained&)> explain = [&](int r, double reference_credit,
                                                             Explained& explained) {
    const IsmResult& result = evaluation.result(r);
    const CompiledIsm& ism = isms_[result.ism];
    const bool judges = seen[model_.isms[result.ism].reference_object];
    for (size_t m = 0; m < ism.members.size(); ++m) {
      if (result.assignment[m] < 0) continue;
      const WorkItem& item = evaluation.item(result.assignment[m]);
      if (item.result >= 0) {
        explain(item.result, result.credit[m], explained);
      } else {
        const int object = ism.members[m].object;
        const double credit =
            result.credit[m] * (static_cast<int>(m) == ism.self_member ? reference_credit : 1.0);
        explained.anywhere[object] = std::max(explained.anywhere[object], credit);
        if (judges) explained.judged[object] += credit;
      }
    }
  };
  // The mean over the subtree's objects of each one's share of its judged
  // slots explained. An ISM whose reference object is not among the input
  // has its members placed around a guess of where the reference would be,
  // up to the tolerance off; a correctly placed member may miss it, and no
  // seen object is judged there, so its slots neither count nor cost. An
  // object with no judged slot counts if any ISM explains it. A correctly
  // placed subset of the objects then has exactly their share of the
  // objects as confidence, whatever the topology; with every object
  // present, every slot is judged.
  std::map<int, double> confidence_of;
  auto confidence = [&](int r) {
    auto known = confidence_of.find(r);
    if (known != confidence_of.end()) return known->second;
    Explained explained;
    explain(r, 1.0, explained);
    const int ism = evaluation.result(r).ism;
    double sum = 0.0;
    for (const auto& [object, count] : judged[ism]) {
      if (count > 0) {
        auto e = explained.judged.find(object);
        if (e != explained.judged.end()) sum += e->second / count;
      } else if (auto a = explained.anywhere.find(object); a != explained.anywhere.end()) {
        sum += a->second;
      }
    }
    const double value = std::clamp(
        sum / static_cast<double>(std::max<size_t>(1, isms_[ism].slots_of_object.size())), 0.0,
        1.0);
    confidence_of.emplace(r, value);
    return value;
  };
  std::stable_sort(roots.begin(), roots.end(),
                   [&](int a, int b) { return confidence(a) > confidence(b); });

  // Builds the instance of result r, its sub-instances, and the input objects it uses.
  std::function<SceneInstance(int, std::set<int>&)> build = [&](int r, std::set<int>& inputs) {
    const IsmResult& result = evaluation.result(r);
    const CompiledIsm& ism = isms_[result.ism];
    SceneInstance instance;
    instance.category = model_.category;
    instance.ism = model_.isms[result.ism].name;
    instance.confidence = confidence(r);
    instance.reference_pose = result.pose;
    auto add_match = [&](int model_object, int input) {
      const bool known =
          std::any_of(instance.matched.begin(), instance.matched.end(),
                      [&](const MatchedObject& m) { return m.model_object == model_object; });
      if (!known) instance.matched.push_back({model_object, input});
      inputs.insert(input);
    };
    for (size_t m = 0; m < ism.members.size(); ++m) {
      const int item = result.assignment[m];
      if (item < 0) continue;
      const WorkItem& work = evaluation.item(item);
      if (work.result >= 0) {
        SceneInstance sub = build(work.result, inputs);
        for (const MatchedObject& match : sub.matched)
          add_match(match.model_object, match.input_index);
        instance.sub_instances.push_back(std::move(sub));
      } else {
        add_match(ism.members[m].object, work.input_index);
      }
    }
    std::sort(instance.matched.begin(), instance.matched.end(),
              [](const MatchedObject& a, const MatchedObject& b) {
                return a.model_object < b.model_object;
              });
    for (int object : ism.subtree_objects) {
      const bool found =
          std::any_of(instance.matched.begin(), instance.matched.end(),
                      [&](const MatchedObject& m) { return m.model_object == object; });
      if (!found) instance.missing.push_back(object);
    }
    instance.coverage = static_cast<double>(instance.matched.size()) /
                        static_cast<double>(std::max<size_t>(1, ism.subtree_objects.size()));
    return instance;
  };

  std::vector<SceneInstance> instances;
  std::set<int> taken;
  for (int r : roots) {
    if (options.max_instances >= 0 && static_cast<int>(instances.size()) >= options.max_instances)
      break;
    if (confidence(r) < options.min_confidence) break;
    std::set<int> inputs;
    SceneInstance instance = build(r, inputs);
    const bool overlaps =
        std::any_of(inputs.begin(), inputs.end(), [&](int i) { return taken.count(i) > 0; });
    if (overlaps) continue;
    taken.insert(inputs.begin(), inputs.end());
    instances.push_back(std::move(instance));
  }
  return instances;
}

}  // namespace sightline::core
