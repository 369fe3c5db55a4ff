#include "clients/sightline/topology_arg.h"

#include <gtest/gtest.h>

#include "clients/sightline/session.h"

namespace sightline::cli {
namespace {

v1::LearnRequest Apply(const std::string& argument) {
  v1::LearnRequest request;
  ApplyTopologyArgument(argument, &request);
  return request;
}

// The message of the usage error the argument raises; "" if it raises none.
std::string ErrorOf(const std::string& argument) {
  try {
    Apply(argument);
  } catch (const CommandError& e) {
    EXPECT_EQ(e.exit_code(), kExitUsage) << argument;
    return e.what();
  }
  return "";
}

TEST(TopologyArgument, NamesSelectStrategies) {
  EXPECT_EQ(Apply("star").strategy(), v1::TOPOLOGY_STRATEGY_STAR);
  EXPECT_EQ(Apply("complete").strategy(), v1::TOPOLOGY_STRATEGY_COMPLETE);
  EXPECT_EQ(Apply("heuristic").strategy(), v1::TOPOLOGY_STRATEGY_HEURISTIC);
  EXPECT_EQ(Apply("optimized").strategy(), v1::TOPOLOGY_STRATEGY_OPTIMIZED);
  EXPECT_EQ(Apply(" star ").strategy(), v1::TOPOLOGY_STRATEGY_STAR);
  EXPECT_EQ(Apply("star").relations_size(), 0);
}

TEST(TopologyArgument, PairsBecomeExplicitRelations) {
  const v1::LearnRequest request = Apply("Cup#1:Plate#1, Plate#1:Knife#1,Fork:Spoon#2");
  EXPECT_EQ(request.strategy(), v1::TOPOLOGY_STRATEGY_EXPLICIT);
  ASSERT_EQ(request.relations_size(), 3);
  EXPECT_EQ(request.relations(0).a().type(), "Cup");
  EXPECT_EQ(request.relations(0).a().id(), "1");
  EXPECT_EQ(request.relations(0).b().type(), "Plate");
  EXPECT_EQ(request.relations(1).a().type(), "Plate");
  EXPECT_EQ(request.relations(1).b().type(), "Knife");
  // An omitted id is "": any id.
  EXPECT_EQ(request.relations(2).a().type(), "Fork");
  EXPECT_EQ(request.relations(2).a().id(), "");
  EXPECT_EQ(request.relations(2).b().id(), "2");
}

TEST(TopologyArgument, SinglePair) {
  const v1::LearnRequest request = Apply("Cup:Plate");
  ASSERT_EQ(request.relations_size(), 1);
  EXPECT_EQ(ObjectRefText(request.relations(0).a()), "Cup");
  EXPECT_EQ(ObjectRefText(request.relations(0).b()), "Plate");
}

TEST(TopologyArgument, ErrorsNameThePairAndTheProblem) {
  EXPECT_EQ(ErrorOf("Cup#1:Plate#1,Plate#1"),
            "--topology: pair 2 \"Plate#1\": missing ':' (expected TYPE[#ID]:TYPE[#ID])");
  EXPECT_NE(ErrorOf("Cup:Plate:Knife").find("pair 1 \"Cup:Plate:Knife\": more than one ':'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("Cup:Plate,,Plate:Knife").find("pair 2 \"\": empty pair"), std::string::npos);
  EXPECT_NE(ErrorOf("Cup:Plate,").find("pair 2 \"\": empty pair"), std::string::npos);
  EXPECT_NE(ErrorOf(":Plate").find("empty object type"), std::string::npos);
  EXPECT_NE(ErrorOf("#1:Plate").find("empty object type"), std::string::npos);
  EXPECT_NE(ErrorOf("Cup#:Plate").find("empty id after '#'"), std::string::npos);
  EXPECT_NE(ErrorOf("Cup#1#2:Plate").find("more than one '#'"), std::string::npos);
  EXPECT_NE(ErrorOf("Cup#1:Cup#1").find("relates an object to itself"), std::string::npos);
  EXPECT_NE(ErrorOf("Cup#1:Plate,Plate:Cup#1").find("pair 2 \"Plate:Cup#1\": pair given twice"),
            std::string::npos);
  EXPECT_NE(ErrorOf("circle").find("is neither star, complete"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("is neither"), std::string::npos);
}

TEST(TopologyArgument, DifferentIdsOfOneTypeAreDifferentObjects) {
  EXPECT_EQ(ErrorOf("Cup#1:Cup#2"), "");
  EXPECT_EQ(ErrorOf("Cup:Cup#1"), "");
}

}  // namespace
}  // namespace sightline::cli
