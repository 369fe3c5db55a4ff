// The rule every stored model passes (storage/model_rules.h).

#include "storage/model_rules.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "assertions.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using ::testing::HasSubstr;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void ExpectRefusal(const v1::SceneModel& model, const std::string& message) {
  const Status status = CheckModelContent(model);
  EXPECT_TRUE(HasCode(status, Code::kInvalidArgument)) << status.message();
  EXPECT_THAT(status.message(), HasSubstr(message));
}

TEST(ModelRules, AWellFormedModelPasses) { EXPECT_TRUE(IsOk(CheckModelContent(Model("m", 2)))); }

TEST(ModelRules, EveryNumberRecognitionReadsMustBeFiniteNamingItsField) {
  v1::SceneModel relation = Model("m", 2);
  relation.mutable_isms(0)->mutable_members(1)->set_relations(3, kNan);
  ExpectRefusal(relation, "model.isms[0].members[1].relations: must be finite");

  v1::SceneModel axis = Model("m", 2);
  axis.mutable_objects(2)->mutable_axis()->set_z(kInf);
  ExpectRefusal(axis, "model.objects[2].axis.z: must be finite");

  v1::SceneModel parameters = Model("m", 2);
  parameters.mutable_parameters()->set_max_angle_deg(-kInf);
  ExpectRefusal(parameters, "model.parameters.max_angle_deg: must be finite");

  // What learning measured is shown, not used: it is not checked.
  v1::SceneModel summary = Model("m", 2);
  summary.mutable_summary()->set_mean_recognition_us(kNan);
  EXPECT_TRUE(IsOk(CheckModelContent(summary)));
}

TEST(ModelRules, IndicesMustStayInsideTheModel) {
  v1::SceneModel empty = Model("m", 2);
  empty.clear_isms();
  ExpectRefusal(empty, "model.isms: must not be empty");

  v1::SceneModel reference = Model("m", 2);
  reference.mutable_isms(1)->set_reference_object(3);
  ExpectRefusal(reference, "model.isms[1].reference_object: out of range");

  v1::SceneModel parent = Model("m", 2);
  parent.mutable_isms(1)->set_parent(1);
  ExpectRefusal(parent, "model.isms[1].parent: must name an earlier ISM");

  v1::SceneModel sub = Model("m", 2);
  sub.mutable_isms(1)->mutable_members(0)->set_sub_ism(0);
  ExpectRefusal(sub, "model.isms[1].members[0].sub_ism: must name a later ISM");

  v1::SceneModel poses = Model("m", 2);
  poses.mutable_isms(0)->mutable_members(0)->add_relations(1);
  ExpectRefusal(poses, "model.isms[0].members[0].relations: must hold 7 numbers per pose");
}

}  // namespace
}  // namespace sightline::storage::testing
