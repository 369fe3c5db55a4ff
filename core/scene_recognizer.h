#pragma once
// Recognition of one scene category with its ISM tree (ism.md §4-§6):
// every object votes for where the reference of each ISM it belongs to would
// be, votes are binned by position, each vote of a bin is tried as the
// hypothesis and verified by back-projecting every member, and sub-scene
// results become objects of the parent ISM, bottom-up to the root.

#include <map>
#include <optional>
#include <vector>

#include "core/present_objects.h"
#include "core/scene_instance.h"
#include "core/scene_model.h"
#include "core/scene_object.h"

namespace sightline::core {

struct RecognitionOptions {
  // Tolerances; the model's own (learned with it) when unset.
  std::optional<RecognitionParameters> parameters;
  double min_confidence = 0.0;  // instances below are dropped
  int max_instances = 1;        // per category; -1 for all
  // False: full credit within the inner edges of the tolerances, none
  // beyond, learning's fixed tolerances unless the parameters fix others
  // (core/tolerance.h), and each relation judged alone (no shared spin of a
  // symmetric reference, no frame fitted to the members), so an
  // arrangement is in or out and a sparser topology accepts all a denser
  // one does. Learning judges topologies this way.
  bool graded = true;
};

namespace detail {
// An offset in a frame of a symmetric object as what a turn of the frame it
// cannot show keeps (height along the axis, distance from it; for a sphere,
// the distance) and the direction the turn moves (from the axis; for a
// sphere, from the centre; zero on it).
struct Turnable {
  double height = 0.0;
  double distance = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
};
}  // namespace detail

// A model compiled for recognition. Immutable after construction, so one
// instance serves many threads at once.
class SceneRecognizer {
 public:
  // Judging: compiled for learning's judge (RecognitionOptions::graded
  // false), whose demonstrated relations merge far less (tolerance.h).
  explicit SceneRecognizer(SceneModel model, bool judging = false);

  const SceneModel& model() const { return model_; }

  // Instances of the category among `objects`, best first. Objects of other
  // types, and objects no geometrically consistent hypothesis explains, are
  // ignored. Instances never share an input object: of two that do, only the
  // more confident is returned.
  std::vector<SceneInstance> Recognize(const std::vector<ObjectObservation>& objects,
                                       const RecognitionOptions& options = {}) const;
  // The same, adding to `work` the elementary steps taken (votes cast,
  // stored relations compared): a measure of its cost that, unlike a clock,
  // gives the same figure on every run.
  std::vector<SceneInstance> Recognize(const std::vector<ObjectObservation>& objects,
                                       const RecognitionOptions& options, long long& work) const;

  // The most confidence an instance can have among objects like `present`:
  // the share of the model's objects some input object can be. Confidence
  // is a mean over the objects of each one's share of its slots explained,
  // and only an input object of its type (and id) explains a slot, so a
  // model below a query's least confidence can be passed over unrecognized.
  double ConfidenceBound(const PresentObjects& present) const;
  // Whether an instance of at least `min_confidence` may be among them.
  bool MayAnswer(const PresentObjects& present, double min_confidence) const {
    const double bound = ConfidenceBound(present);
    return bound > 0.0 && bound >= min_confidence;
  }

 private:
  struct Member {
    int object = -1;
    int sub_ism = -1;
    ObjectSymmetry compare;  // what of the member's orientation is observable
    // The symmetry of the member's object; for a sub-scene, of its reference,
    // used when the sub-scene's own spin could not be resolved.
    ObjectSymmetry object_symmetry;
    bool casts_votes = false;
    // Supports a hypothesis only where its own vote lands near it: false for
    // non-voters and for members whose vote carries a spin not compared.
    bool needs_own_vote = false;
    std::vector<Eigen::Isometry3d> T_ref_member;  // sorted by key
    std::vector<Eigen::Isometry3d> T_member_ref;
    // The symmetry of the ISM's reference: what of the frame is observed.
    ObjectSymmetry frame;
    // Per relation, ascending: one coordinate of its translation that a
    // turn of the frame about what it cannot observe keeps (x, y or z for
    // an asymmetric reference, the distance from the axis or the height
    // along it, the distance), the one along which the relations spread most.
    int key_axis = 0;
    std::vector<double> key;
    // Per relation, for a symmetric reference: what a turn keeps and moves.
    std::vector<detail::Turnable> turnable;
    std::vector<Eigen::Vector3d> axis_in_ref;           // R_ref_member * object_symmetry.axis
    std::vector<Eigen::Vector3d> frame_axis_in_member;  // R_ref_member^T * frame.axis, axial frames
    // The range of the relations' distances between reference and member,
    // which no turn changes: the first, cheapest test of a support.
    double min_distance = 0.0;
    double max_distance = 0.0;
    // How far a demonstrated relation is from its nearest other one, the
    // median over the relations: in position (metres) and orientation
    // (radians). A new variation of the scene falls about this far from
    // the demonstrated ones, so it widens the tolerance.
    double spread = 0.0;
    double spread_angle = 0.0;
    // Where the member is among all members of the model, for tables a
    // recognition works out once per member.
    int index = 0;
  };
  struct CompiledIsm {
    std::vector<Member> members;
    int self_member = 0;
    ObjectSymmetry reference_symmetry;
    std::vector<int> subtree_objects;
    // Leaf slots of each object of the subtree: an object that appears in
    // several ISMs of the tree fills several.
    std::map<int, int> slots_of_object;
  };
  class Evaluation;

  // Per ISM, per object of its subtree: the object's leaf slots in ISMs
  // whose reference object the input holds (`seen`, per model object); 0
  // for an object with none.
  std::vector<std::map<int, int>> JudgedSlots(const std::vector<bool>& seen) const;

  SceneModel model_;
  std::vector<CompiledIsm> isms_;
  int n_members_ = 0;  // over all ISMs
};

}  // namespace sightline::core
