#include "core/present_objects.h"

#include <gtest/gtest.h>

namespace sightline::core {
namespace {

ObjectObservation Object(std::string type, std::string id) {
  ObjectObservation o;
  o.type = std::move(type);
  o.id = std::move(id);
  return o;
}

TEST(PresentObjects, AModelObjectIsPresentWhereAnInputCouldBeIt) {
  const std::vector<ObjectObservation> objects = {Object("Cup", "a"), Object("Plate", ""),
                                                  Object("Cup", "c")};
  const PresentObjects present(objects);
  EXPECT_TRUE(present.Has("Cup", "a"));
  EXPECT_TRUE(present.Has("Cup", ""));     // the model object takes any id
  EXPECT_FALSE(present.Has("Cup", "b"));   // another instance of the type
  EXPECT_TRUE(present.Has("Plate", "x"));  // the input object has no id
  EXPECT_TRUE(present.Has("Plate", ""));
  EXPECT_FALSE(present.Has("Fork", ""));
  EXPECT_TRUE(present.Has("Cup", "c"));
  const std::vector<ObjectObservation> none;
  EXPECT_FALSE(PresentObjects(none).Has("Cup", ""));
}

}  // namespace
}  // namespace sightline::core
