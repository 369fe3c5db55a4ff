#include "clients/sightline/dot.h"

#include <gtest/gtest.h>

#include <cctype>
#include <string>

#include "tests/clients/object_ref.h"

namespace sightline::cli {
namespace {

using testing::Ref;

void AddRelation(v1::SceneModel& model, const v1::ObjectRef& a, const v1::ObjectRef& b) {
  auto* relation = model.add_topology();
  *relation->mutable_a() = a;
  *relation->mutable_b() = b;
}

// Four objects, one with an empty id and one whose type needs escaping; a
// root ISM with a leaf and a sub-scene of two leaves.
v1::SceneModel SmallModel() {
  v1::SceneModel model;
  model.set_name("breakfast");
  model.set_version(3);
  const std::pair<const char*, const char*> objects[] = {
      {"Plate", "1"}, {"Cup", ""}, {"Mug \"Big\"", "2"}, {"Knife\\Fork", "1"}};
  for (const auto& [type, id] : objects) {
    auto* object = model.add_objects();
    object->set_type(type);
    object->set_id(id);
  }
  AddRelation(model, Ref("Plate", "1"), Ref("Cup", ""));
  AddRelation(model, Ref("Mug \"Big\"", "2"), Ref("Knife\\Fork", "1"));
  AddRelation(model, Ref("Plate", "1"), Ref("Mug \"Big\"", "2"));

  auto* root = model.add_isms();
  root->set_name("breakfast");
  root->set_reference_object(0);
  root->set_leaf_count(3);
  root->add_members()->set_object(1);
  root->add_members()->set_sub_ism(1);
  auto* sub = model.add_isms();
  sub->set_name("breakfast_sub0");
  sub->set_reference_object(2);
  sub->set_parent(0);
  sub->set_leaf_count(2);
  sub->add_members()->set_object(2);
  sub->add_members()->set_object(3);
  return model;
}

// Occurrences of `pattern` in `text`, where '#' in the pattern stands for
// one or more digits. (std::regex trips GCC 12's -Wmaybe-uninitialized
// under the sanitizers.)
int Count(const std::string& text, const std::string& pattern) {
  auto matches_at = [&](size_t at) {
    size_t t = at;
    for (char p : pattern) {
      if (p == '#') {
        const size_t start = t;
        while (t < text.size() && std::isdigit(static_cast<unsigned char>(text[t]))) ++t;
        if (t == start) return false;
      } else if (t >= text.size() || text[t++] != p) {
        return false;
      }
    }
    return true;
  };
  int count = 0;
  for (size_t at = 0; at < text.size(); ++at) count += matches_at(at) ? 1 : 0;
  return count;
}

TEST(FormatModelDot, OneDigraphWithATopologyAndATreeCluster) {
  const std::string dot = FormatModelDot(SmallModel());
  EXPECT_TRUE(dot.starts_with("digraph scene_model {\n  label=\"breakfast version 3\";\n")) << dot;
  EXPECT_TRUE(dot.ends_with("  }\n}\n")) << dot;
  EXPECT_EQ(Count(dot, "digraph "), 1) << dot;
  EXPECT_EQ(Count(dot, "subgraph cluster_topology {"), 1) << dot;
  EXPECT_EQ(Count(dot, "subgraph cluster_tree {"), 1) << dot;
  EXPECT_LT(dot.find("cluster_topology"), dot.find("cluster_tree"));
  EXPECT_EQ(Count(dot, "{"), Count(dot, "}")) << dot;
}

TEST(FormatModelDot, ANodePerObjectAndAnUndirectedEdgePerRelation) {
  const std::string dot = FormatModelDot(SmallModel());
  EXPECT_EQ(Count(dot, "\n    o# [label="), 4) << dot;
  EXPECT_NE(dot.find("    o0 [label=\"Plate#1\"];\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    o1 [label=\"Cup\"];\n"), std::string::npos) << dot;  // empty id
  EXPECT_EQ(Count(dot, "[dir=none]"), 3) << dot;
  EXPECT_NE(dot.find("    o0 -> o1 [dir=none];\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    o2 -> o3 [dir=none];\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    o0 -> o2 [dir=none];\n"), std::string::npos) << dot;
}

TEST(FormatModelDot, LabelsEscapeQuotesAndBackslashes) {
  const std::string dot = FormatModelDot(SmallModel());
  EXPECT_NE(dot.find(R"(    o2 [label="Mug \"Big\"#2"];)"), std::string::npos) << dot;
  EXPECT_NE(dot.find(R"(    o3 [label="Knife\\Fork#1"];)"), std::string::npos) << dot;
  // No raw quote inside a label: each line holds an even number of
  // unescaped quotes.
  std::size_t start = 0;
  while (start < dot.size()) {
    const std::size_t end = dot.find('\n', start);
    const std::string line = dot.substr(start, end - start);
    int quotes = 0;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '\\') {
        ++i;
      } else if (line[i] == '"') {
        ++quotes;
      }
    }
    EXPECT_EQ(quotes % 2, 0) << line;
    start = end + 1;
  }
}

TEST(FormatModelDot, ANodePerIsmAndAnEdgePerMember) {
  const std::string dot = FormatModelDot(SmallModel());
  EXPECT_EQ(Count(dot, "\n    i# [label="), 2) << dot;
  // Name, reference object and leaf count on three lines.
  EXPECT_NE(dot.find(R"(    i0 [label="breakfast\nreference Plate#1\n3 leaves"];)"),
            std::string::npos)
      << dot;
  EXPECT_NE(dot.find(R"(    i1 [label="breakfast_sub0\nreference Mug \"Big\"#2\n2 leaves"];)"),
            std::string::npos)
      << dot;
  // The sub-scene member points at the child ISM, each leaf at a node of its own.
  EXPECT_NE(dot.find("    i0 -> i1;\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    m0_0 [label=\"Cup\", shape=ellipse];\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    i0 -> m0_0;\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    i1 -> m1_0;\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    i1 -> m1_1;\n"), std::string::npos) << dot;
  EXPECT_EQ(Count(dot, "\n    i# -> "), 4) << dot;
}

TEST(FormatModelDot, BadReferencesAreDrawnDashedNotDropped) {
  v1::SceneModel model = SmallModel();
  AddRelation(model, Ref("Cup", ""), Ref("Spoon", "9"));  // no such object
  model.mutable_isms(0)->mutable_members(0)->set_object(7);
  model.mutable_isms(1)->add_members()->set_sub_ism(5);
  const std::string dot = FormatModelDot(model);
  EXPECT_NE(dot.find("    x0 [label=\"Spoon#9\", style=dashed];\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    o1 -> x0 [dir=none];\n"), std::string::npos) << dot;
  EXPECT_NE(dot.find("    m0_0 [label=\"<object 7?>\", shape=ellipse, style=dashed];\n"),
            std::string::npos)
      << dot;
  EXPECT_NE(dot.find("    m1_2 [label=\"<ISM 5?>\", shape=ellipse, style=dashed];\n"),
            std::string::npos)
      << dot;
  EXPECT_NE(dot.find("    i1 -> m1_2;\n"), std::string::npos) << dot;
}

}  // namespace
}  // namespace sightline::cli
