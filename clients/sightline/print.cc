#include "clients/sightline/print.h"

#include <google/protobuf/util/time_util.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include "clients/sightline/learn_arguments.h"
#include "clients/sightline/session.h"
#include "clients/sightline/topology_arg.h"

namespace sightline::cli {
namespace {

using Rows = std::vector<std::vector<std::string>>;

std::string Fixed(double value, int digits) {
  // No "-0.0" for values that round to zero.
  if (std::abs(value) < 0.5 * std::pow(10.0, -digits)) value = 0;
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

std::string Percent(double fraction) { return Fixed(100.0 * fraction, 1) + "%"; }

std::string Time(const google::protobuf::Timestamp& time) {
  if (time.seconds() == 0 && time.nanos() == 0) return "-";
  return google::protobuf::util::TimeUtil::ToString(time);
}

// "TOPOLOGY_STRATEGY_STAR" -> "star"; the number when the enum value is
// newer than this client.
std::string EnumText(const std::string& name, const std::string& prefix, int value) {
  if (name.empty()) return std::to_string(value);
  std::string text = name.starts_with(prefix) ? name.substr(prefix.size()) : name;
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string StrategyText(v1::TopologyStrategy strategy) {
  return EnumText(v1::TopologyStrategy_Name(strategy), "TOPOLOGY_STRATEGY_", strategy);
}
std::string OptimizerText(v1::Optimizer optimizer) {
  return EnumText(v1::Optimizer_Name(optimizer), "OPTIMIZER_", optimizer);
}
std::string StateText(v1::JobState state) {
  return EnumText(v1::JobState_Name(state), "JOB_STATE_", state);
}
std::string SymmetryText(v1::Symmetry symmetry) {
  return EnumText(v1::Symmetry_Name(symmetry), "SYMMETRY_", symmetry);
}

std::string Plural(long long count, const std::string& singular, const std::string& plural) {
  return std::to_string(count) + " " + (count == 1 ? singular : plural);
}

std::string ObjectText(const v1::ObjectObservation& object) {
  v1::ObjectRef ref;
  ref.set_type(object.type());
  ref.set_id(object.id());
  return ObjectRefText(ref);
}

// Columns padded to their widest cell; the last column is not padded.
std::string Table(const Rows& rows, const std::string& indent = "") {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    if (widths.size() < row.size()) widths.resize(row.size(), 0);
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line = indent;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += row[c];
      if (c + 1 < row.size()) line += std::string(widths[c] - row[c].size() + 2, ' ');
    }
    out += line + "\n";
  }
  return out;
}

std::string SymmetryDescription(v1::Symmetry symmetry, const v1::Vector3& axis) {
  std::string text = SymmetryText(symmetry);
  if (symmetry == v1::SYMMETRY_AXIAL) {
    const bool unset = axis.x() == 0 && axis.y() == 0 && axis.z() == 0;
    text += unset ? " about (0, 1, 0)"
                  : " about (" + Fixed(axis.x(), 3) + ", " + Fixed(axis.y(), 3) + ", " +
                        Fixed(axis.z(), 3) + ")";
  }
  return text;
}

// A rate measured on the fresh test set of topology selection, with the
// number of test configurations it is a share of.
std::string TestSetRate(double rate, int configurations, const std::string& kind) {
  if (rate < 0) return "not measured";
  std::string text = Percent(rate);
  if (configurations > 0)
    text += " of " + std::to_string(configurations) + " " + kind + " test configurations";
  return text;
}

double ProgressFraction(const v1::JobProgress& progress) {
  return std::isfinite(progress.fraction()) ? std::clamp(progress.fraction(), 0.0, 1.0) : 0.0;
}

class ModelPrinter {
 public:
  explicit ModelPrinter(const v1::SceneModel& model) : model_(model) {}

  std::string ObjectName(int index) const {
    if (index < 0 || index >= model_.objects_size())
      return "<object " + std::to_string(index) + "?>";
    v1::ObjectRef ref;
    ref.set_type(model_.objects(index).type());
    ref.set_id(model_.objects(index).id());
    return ObjectRefText(ref);
  }

  std::string IsmHeader(const v1::Ism& ism) const {
    std::string text = ism.name() + "  reference " + ObjectName(ism.reference_object());
    if (ism.anchor_object() >= 0) text += "  anchor " + ObjectName(ism.anchor_object());
    return text + "  " + Plural(ism.leaf_count(), "leaf", "leaves");
  }

  // The members of ISM `index` below `indent`, sub-ISMs recursively. A
  // malformed tree (bad index, cycle) is shown as such, not followed.
  void Members(int index, const std::string& indent, std::set<int>& shown, std::string& out) const {
    const v1::Ism& ism = model_.isms(index);
    for (int m = 0; m < ism.members_size(); ++m) {
      const v1::IsmMember& member = ism.members(m);
      const bool last = m + 1 == ism.members_size();
      const std::string relations = "  " + Plural(member.relation_count(), "relation", "relations");
      out += indent + (last ? "└─ " : "├─ ");
      if (member.node_case() != v1::IsmMember::kSubIsm) {
        out += ObjectName(member.object()) + relations + "\n";
        continue;
      }
      const int sub = member.sub_ism();
      if (sub < 0 || sub >= model_.isms_size()) {
        out += "<ISM " + std::to_string(sub) + "?>" + relations + "\n";
      } else if (!shown.insert(sub).second) {
        out += model_.isms(sub).name() + relations + "  (already shown above)\n";
      } else {
        out += "sub-scene " + IsmHeader(model_.isms(sub)) + relations + "\n";
        Members(sub, indent + (last ? "   " : "│  "), shown, out);
      }
    }
  }

  std::string Tree() const {
    if (model_.isms_size() == 0) return "";
    std::string out = "ISM tree (" + Plural(model_.isms_size(), "ISM", "ISMs") + "):\n";
    out += "  " + IsmHeader(model_.isms(0)) + "\n";
    std::set<int> shown = {0};
    Members(0, "  ", shown, out);
    return out;
  }

 private:
  const v1::SceneModel& model_;
};

void AppendInstance(const v1::SceneInstance& instance, const std::string& indent, bool root,
                    std::string& out) {
  std::string header =
      root ? instance.category() + "  version " + std::to_string(instance.model_version())
           : "sub-scene " + instance.ism();
  if (root && !instance.ism().empty() && instance.ism() != instance.category()) {
    header += "  ISM " + instance.ism();
  }
  const int found = instance.matched_objects_size();
  const int total = found + instance.missing_objects_size();
  const std::string coverage = total > 0 ? std::to_string(found) + "/" + std::to_string(total)
                                         : Percent(instance.coverage());
  out += indent + header + "  confidence " + Percent(instance.confidence()) + "  coverage " +
         coverage + "\n";
  out += indent + "  reference  " + FormatPose(instance.reference_pose()) + "\n";

  Rows matched;
  for (const v1::MatchedObject& match : instance.matched_objects()) {
    matched.push_back(
        {ObjectRefText(match.model_object()), "← input [" + std::to_string(match.input_index()) +
                                                  "] " + ObjectRefText(match.input_object())});
  }
  if (!matched.empty()) {
    out += indent + "  matched\n" + Table(matched, indent + "    ");
  }
  if (instance.missing_objects_size() > 0) {
    std::string missing;
    for (const v1::ObjectRef& ref : instance.missing_objects()) {
      missing += (missing.empty() ? "" : ", ") + ObjectRefText(ref);
    }
    out += indent + "  missing    " + missing + "\n";
  }
  for (const v1::SceneInstance& sub : instance.sub_instances())
    AppendInstance(sub, indent + "    ", false, out);
}

}  // namespace

std::string FormatDemonstrationLine(const v1::Demonstration& demonstration) {
  return demonstration.id() + "  " + demonstration.category() + "  " +
         Plural(demonstration.snapshot_count(), "snapshot", "snapshots") + ", " +
         Plural(demonstration.object_count(), "object", "objects") + "\n";
}

std::string FormatDemonstrationTable(const std::vector<v1::Demonstration>& demonstrations) {
  if (demonstrations.empty()) return "no demonstrations\n";
  Rows rows = {{"ID", "CATEGORY", "SNAPSHOTS", "OBJECTS", "CREATED", "SOURCE"}};
  for (const auto& d : demonstrations) {
    rows.push_back({d.id(), d.category(), std::to_string(d.snapshot_count()),
                    std::to_string(d.object_count()), Time(d.created_at()), d.source()});
  }
  return Table(rows);
}

std::string FormatDemonstration(const v1::Demonstration& d) {
  Rows rows = {
      {"id", d.id()},
      {"category", d.category()},
      {"source", d.source().empty() ? "-" : d.source()},
      {"idempotency key", d.idempotency_key().empty() ? "-" : d.idempotency_key()},
      {"snapshots", std::to_string(d.snapshot_count())},
      {"objects", std::to_string(d.object_count())},
      {"created", Time(d.created_at())},
      {"sha256", d.sha256()},
  };
  std::string out = Table(rows);
  if (d.object_types_size() > 0) {
    Rows types;
    for (const auto& type : d.object_types()) {
      types.push_back({type.type(), SymmetryDescription(type.symmetry(), type.axis())});
    }
    out += "object types:\n" + Table(types, "  ");
  }
  for (int s = 0; s < d.snapshots_size(); ++s) {
    out += "snapshot " + std::to_string(s) + ":\n";
    Rows objects;
    for (const auto& object : d.snapshots(s).objects()) {
      objects.push_back({ObjectText(object), FormatPose(object.pose())});
    }
    out += Table(objects, "  ");
  }
  return out;
}

int ProgressPercent(const v1::JobProgress& progress) {
  return static_cast<int>(std::lround(ProgressFraction(progress) * 100));
}

std::string FormatProgress(const v1::JobProgress& progress) {
  constexpr int kWidth = 20;
  const int filled = static_cast<int>(std::lround(ProgressFraction(progress) * kWidth));
  std::string stage = progress.stage().empty() ? "waiting" : progress.stage();
  stage.resize(std::max<std::size_t>(stage.size(), 10), ' ');
  std::string percent = std::to_string(ProgressPercent(progress)) + "%";
  percent.insert(0, 4 - std::min<std::size_t>(percent.size(), 4), ' ');
  std::string line =
      stage + "  [" + std::string(filled, '#') + std::string(kWidth - filled, '-') + "] " + percent;
  if (progress.stage() == kSearchStage) {
    // The search and its best topology so far. A false-positive rate of 0 is
    // a result here, so it shows; negative means no topology evaluated yet,
    // an infinite cost none admissible yet.
    line += "  iteration " + std::to_string(progress.iteration());
    if (std::isfinite(progress.best_cost()))
      line += "  best cost " + Fixed(progress.best_cost(), 3);
    if (progress.false_positive_rate() >= 0)
      line += "  FP " + Percent(progress.false_positive_rate());
    if (progress.mean_recognition_us() > 0)
      line += "  " + Fixed(progress.mean_recognition_us(), 0) + " µs";
  } else {
    // Only the figures a stage set; -1 (not measured) and an infinite cost
    // are not set either.
    if (progress.iteration() != 0) line += "  iteration " + std::to_string(progress.iteration());
    if (progress.best_cost() != 0 && std::isfinite(progress.best_cost()))
      line += "  best cost " + Fixed(progress.best_cost(), 4);
    if (progress.false_positive_rate() > 0)
      line += "  false positives " + Percent(progress.false_positive_rate());
    if (progress.mean_recognition_us() > 0)
      line += "  recognition " + Fixed(progress.mean_recognition_us(), 1) + " µs";
  }
  if (!progress.message().empty()) line += "  " + progress.message();
  return line;
}

std::string FormatJob(const v1::Job& job) {
  Rows rows = {
      {"id", job.id()},
      {"category", job.category()},
      {"state", StateText(job.state())},
      {"strategy", StrategyText(job.request().strategy())},
      {"progress", FormatProgress(job.progress())},
      {"created", Time(job.created_at())},
      {"started", Time(job.started_at())},
      {"finished", Time(job.finished_at())},
  };
  if (job.state() == v1::JOB_STATE_SUCCEEDED)
    rows.push_back({"model version", std::to_string(job.model_version())});
  if (job.error_code() != 0 || !job.error_message().empty()) {
    rows.push_back({"error", StatusCodeName(static_cast<grpc::StatusCode>(job.error_code())) +
                                 ": " + job.error_message()});
  }
  std::string out = Table(rows);
  if (job.has_summary()) out += "summary:\n" + FormatLearnSummary(job.summary());
  return out;
}

std::string FormatLearnSummary(const v1::LearnSummary& s) {
  Rows rows = {
      {"strategy", StrategyText(s.strategy())},
  };
  if (s.optimizer() != v1::OPTIMIZER_UNSPECIFIED) {
    const std::string argument = OptimizerArgument(s.optimizer());
    rows.push_back({"optimizer", argument.empty() ? OptimizerText(s.optimizer()) : argument});
  }
  rows.insert(
      rows.end(),
      {
          {"snapshots",
           std::to_string(s.snapshot_count()) +
               (s.selection_snapshot_count() > 0 &&
                        s.selection_snapshot_count() < s.snapshot_count()
                    ? " (topology selected on " + std::to_string(s.selection_snapshot_count()) + ")"
                    : "")},
          {"objects", std::to_string(s.object_count())},
          {"relations", std::to_string(s.relation_count())},
          {"ISMs", std::to_string(s.ism_count())},
          {"tree height", std::to_string(s.tree_height())},
          {"relation poses", std::to_string(s.stored_relation_poses())},
          {"false positives", TestSetRate(s.false_positive_rate(), s.test_invalid(), "invalid")},
          {"false negatives", TestSetRate(s.false_negative_rate(), s.test_valid(), "valid")},
          {"recognition", s.mean_recognition_us() < 0
                              ? "not measured"
                              : Fixed(s.mean_recognition_us(), 1) + " µs mean"},
          {"evaluations", std::to_string(s.evaluations())},
          {"iterations", std::to_string(s.iterations())},
          {"duration", Fixed(s.duration_s(), 2) + " s"},
          {"search", s.search_s() > 0 ? Fixed(s.search_s(), 2) + " s" : "-"},
          {"termination", s.termination().empty() ? "-" : s.termination()},
      });
  std::string out = Table(rows, "  ");
  if (!s.brief_report().empty()) {
    out += "  report:\n";
    std::size_t start = 0;
    while (start < s.brief_report().size()) {
      const std::size_t end = s.brief_report().find('\n', start);
      out += "    " + s.brief_report().substr(start, end - start) + "\n";
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  return out;
}

std::string FormatModelTable(const std::vector<v1::SceneModel>& models) {
  if (models.empty()) return "no models\n";
  Rows rows = {{"NAME", "VERSION", "OBJECTS", "ISMS", "STRATEGY", "CREATED"}};
  std::string damaged;
  for (const auto& m : models) {
    if (!m.damage().empty()) {
      rows.push_back(
          {m.name(), std::to_string(m.version()), "-", "-", "DAMAGED", Time(m.created_at())});
      damaged += m.name() + " version " + std::to_string(m.version()) + ": " + m.damage() + "\n";
      continue;
    }
    rows.push_back({m.name(), std::to_string(m.version()), std::to_string(m.objects_size()),
                    std::to_string(m.isms_size()), StrategyText(m.summary().strategy()),
                    Time(m.created_at())});
  }
  if (damaged.empty()) return Table(rows);
  return Table(rows) + "\nDAMAGED (recognition skips them; sightline admin check tells more):\n" +
         damaged;
}

std::string FormatDetectorNoise(const v1::DetectorNoise& noise) {
  std::string text;
  if (noise.has_position_m()) text = Fixed(noise.position_m(), 3) + " m";
  if (noise.has_angle_deg()) text += (text.empty() ? "" : ", ") + Fixed(noise.angle_deg(), 1) + "°";
  return text;
}

std::string FormatModel(const v1::SceneModel& model) {
  std::string demonstrations;
  for (const auto& id : model.demonstration_ids())
    demonstrations += (demonstrations.empty() ? "" : ", ") + id;
  const v1::RecognitionParameters& parameters = model.parameters();
  const std::string noise = FormatDetectorNoise(parameters.detector_noise());
  Rows rows = {
      {"model", model.name()},
      {"version", std::to_string(model.version())},
      {"created", Time(model.created_at())},
      {"sha256", model.sha256()},
      {"job", model.job_id().empty() ? "-" : model.job_id()},
      {"demonstrations", demonstrations.empty() ? "-" : demonstrations},
      {"detector noise", noise.empty() ? "-" : noise},
  };
  // Fixed tolerances, where the model has them, instead of the derived ones.
  if (parameters.bin_size() > 0)
    rows.push_back({"bin size", Fixed(parameters.bin_size(), 3) + " m"});
  if (parameters.max_angle_deg() > 0)
    rows.push_back({"max angle", Fixed(parameters.max_angle_deg(), 1) + "°"});
  std::string out = Table(rows);

  const ModelPrinter printer(model);
  Rows objects;
  for (int i = 0; i < model.objects_size(); ++i) {
    const auto& object = model.objects(i);
    objects.push_back({"[" + std::to_string(i) + "]", printer.ObjectName(i),
                       SymmetryDescription(object.symmetry(), object.axis())});
  }
  out += "objects (" + std::to_string(model.objects_size()) + "):\n" + Table(objects, "  ");

  std::string pairs;
  for (const auto& relation : model.topology()) {
    pairs += (pairs.empty() ? "" : ",") + ObjectRefText(relation.a()) + ":" +
             ObjectRefText(relation.b());
  }
  out += "topology (" + Plural(model.topology_size(), "pair", "pairs") +
         "):" + (pairs.empty() ? "" : " " + pairs) + "\n";
  out += printer.Tree();
  if (model.has_summary()) out += "summary:\n" + FormatLearnSummary(model.summary());
  return out;
}

std::string FormatPose(const v1::Pose& pose) {
  const auto& p = pose.position();
  const auto& q = pose.orientation();
  std::string text =
      "position (" + Fixed(p.x(), 3) + ", " + Fixed(p.y(), 3) + ", " + Fixed(p.z(), 3) + ") m";
  const Eigen::Quaterniond rotation(q.w(), q.x(), q.y(), q.z());
  if (rotation.norm() == 0 || !std::isfinite(rotation.norm())) return text + "  orientation unset";
  // Z-Y-X (yaw, pitch, roll) read off the rotation matrix, each in (-180°, 180°].
  const Eigen::Matrix3d R = rotation.normalized().toRotationMatrix();
  constexpr double kToDeg = 180.0 / std::numbers::pi;
  const double yaw = std::atan2(R(1, 0), R(0, 0)) * kToDeg;
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0)) * kToDeg;
  const double roll = std::atan2(R(2, 1), R(2, 2)) * kToDeg;
  return text + "  yaw " + Fixed(yaw, 1) + "°  pitch " + Fixed(pitch, 1) + "°  roll " +
         Fixed(roll, 1) + "°";
}

std::string FormatRecognizeResponse(const v1::RecognizeResponse& response) {
  if (response.instances_size() == 0) return "no scene recognized\n";
  std::string out;
  for (int i = 0; i < response.instances_size(); ++i) {
    if (i > 0) out += "\n";
    AppendInstance(response.instances(i), "", true, out);
  }
  return out;
}

namespace {

double Yaw(const v1::Pose& pose) {
  const auto& q = pose.orientation();
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

std::string MapSize(const v1::OccupancyMap& map) {
  return std::to_string(map.width()) + " x " + std::to_string(map.height()) + " cells of " +
         Fixed(map.resolution(), 4) + " m (" + Fixed(map.width() * map.resolution(), 2) + " x " +
         Fixed(map.height() * map.resolution(), 2) + " m)";
}

}  // namespace

std::string FormatEnvironmentLine(const v1::Environment& environment) {
  const v1::OccupancyMap& map = environment.map();
  const auto& origin = map.origin().position();
  std::string out = environment.name() + "  version " + std::to_string(environment.version()) +
                    "  " + MapSize(map) + ", origin (" + Fixed(origin.x(), 3) + ", " +
                    Fixed(origin.y(), 3) + ")";
  const double yaw_deg = Yaw(map.origin()) * 180.0 / std::numbers::pi;
  if (std::abs(yaw_deg) >= 0.05) out += " yaw " + Fixed(yaw_deg, 1) + "°";
  return out + "\n";
}

std::string FormatEnvironmentTable(const std::vector<v1::Environment>& environments) {
  if (environments.empty()) return "no environments\n";
  Rows rows = {{"NAME", "VERSION", "CELLS", "RESOLUTION", "CREATED"}};
  for (const auto& e : environments) {
    rows.push_back({e.name(), std::to_string(e.version()),
                    std::to_string(e.map().width()) + "x" + std::to_string(e.map().height()),
                    Fixed(e.map().resolution(), 4) + " m", Time(e.created_at())});
  }
  return Table(rows);
}

std::string FormatPredictPosesResponse(const v1::PredictPosesResponse& response) {
  if (response.poses_size() == 0)
    return "nothing to predict: no recognized scene misses an object\n";
  std::string out = "predicted from\n";
  for (int i = 0; i < response.instances_size(); ++i) {
    const v1::SceneInstance& instance = response.instances(i);
    out += "  [" + std::to_string(i) + "] " + instance.category() + " v" +
           std::to_string(instance.model_version()) + "  confidence " +
           Fixed(instance.confidence(), 3) + "  " +
           Plural(instance.missing_objects_size(), "object missing", "objects missing") + "\n";
  }
  struct Cloud {
    int count = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> points;
    std::set<std::string> categories;
  };
  std::map<std::string, Cloud> clouds;
  for (const v1::PredictedPose& pose : response.poses()) {
    Cloud& cloud = clouds[ObjectRefText(pose.object())];
    const auto& p = pose.pose().position();
    cloud.points.emplace_back(p.x(), p.y(), p.z());
    cloud.sum += cloud.points.back();
    cloud.categories.insert(pose.category());
  }
  Rows rows = {{"OBJECT", "POSES", "MEAN POSITION", "SPREAD", "FROM"}};
  for (auto& [object, cloud] : clouds) {
    const Eigen::Vector3d mean = cloud.sum / static_cast<double>(cloud.points.size());
    double squares = 0.0;
    for (const Eigen::Vector3d& p : cloud.points) squares += (p - mean).squaredNorm();
    std::string from;
    for (const std::string& c : cloud.categories) from += (from.empty() ? "" : ", ") + c;
    rows.push_back(
        {object, std::to_string(cloud.points.size()),
         "(" + Fixed(mean.x(), 3) + ", " + Fixed(mean.y(), 3) + ", " + Fixed(mean.z(), 3) + ")",
         Fixed(std::sqrt(squares / cloud.points.size()), 3) + " m", from});
  }
  return out + Table(rows);
}

std::string FormatNextBestViewResponse(const v1::NextBestViewResponse& response) {
  if (!response.found()) {
    return "no view: " + response.reason() + "\n  " +
           Plural(response.active_poses(), "predicted pose", "predicted poses") +
           " still active, " + Plural(response.candidates(), "view", "views") + " rated\n";
  }
  const v1::View& view = response.view();
  const v1::RobotState& robot = view.robot();
  const v1::ViewRating& rating = response.rating();
  std::string types;
  for (const std::string& type : view.object_types()) types += (types.empty() ? "" : ", ") + type;
  std::string out;
  out += "drive to   x " + Fixed(robot.x(), 3) + "  y " + Fixed(robot.y(), 3) + "  yaw " +
         Fixed(robot.yaw_deg(), 1) + "°  (" + Fixed(rating.travel_distance(), 2) + " m)\n";
  out += "point      pan " + Fixed(robot.pan_deg(), 1) + "°  tilt " + Fixed(robot.tilt_deg(), 1) +
         "°\n";
  out += "camera     " + FormatPose(view.camera_pose()) + "\n";
  out += "search     " + types + "\n";
  out += "covers     " + std::to_string(response.covered_poses()) + " of " +
         std::to_string(response.active_poses()) + " active predicted poses\n";
  out += "rating     " + Fixed(rating.rating(), 4) + "  utility " + Fixed(rating.utility(), 3) +
         " (" + Fixed(rating.utility_normalized(), 3) + " of the best)\n";
  out += "inverse costs  travel " + Fixed(rating.base_travel(), 3) + "  rotation " +
         Fixed(rating.base_rotation(), 3) + "  pan/tilt " + Fixed(rating.pan_tilt(), 3) +
         "  recognition " + Fixed(rating.recognition(), 3) + "\n";
  out += "planning   " + Plural(response.iterations(), "iteration", "iterations") + ", " +
         Plural(response.candidates(), "view", "views") + " rated\n";
  return out;
}

}  // namespace sightline::cli
