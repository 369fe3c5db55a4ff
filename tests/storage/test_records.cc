#include "test_records.h"

namespace sightline::storage::testing {
namespace {

void AddObject(v1::Snapshot& snapshot, const std::string& type, const std::string& id, double x) {
  v1::ObjectObservation& object = *snapshot.add_objects();
  object.set_type(type);
  object.set_id(id);
  object.mutable_pose()->mutable_position()->set_x(x);
  object.mutable_pose()->mutable_position()->set_y(0.5 * x);
  object.mutable_pose()->mutable_orientation()->set_w(1.0);
  object.set_confidence(0.9);
}

}  // namespace

v1::Demonstration Demo(const std::string& category, int snapshots, int seed,
                       const std::string& idempotency_key) {
  v1::Demonstration demo;
  demo.set_category(category);
  demo.set_source("test seed " + std::to_string(seed));
  demo.set_idempotency_key(idempotency_key);
  v1::ObjectType& cup = *demo.add_object_types();
  cup.set_type("Cup");
  cup.set_symmetry(v1::SYMMETRY_AXIAL);
  for (int i = 0; i < snapshots; ++i) {
    v1::Snapshot& snapshot = *demo.add_snapshots();
    AddObject(snapshot, "Cup", "1", seed + 0.01 * i);
    AddObject(snapshot, "Plate", "1", seed + 0.02 * i);
    if (i % 2 == 1) AddObject(snapshot, "Cup", "2", seed + 0.03 * i);
  }
  return demo;
}

v1::SceneModel Model(const std::string& name, int seed, int poses) {
  v1::SceneModel model;
  model.set_name(name);
  for (const char* type : {"Cup", "Plate", "Fork"}) {
    v1::ModelObject& object = *model.add_objects();
    object.set_type(type);
    object.set_id("1");
  }
  for (int i = 0; i < 2; ++i) {
    v1::Ism& ism = *model.add_isms();
    ism.set_name(name + "_" + std::to_string(i));
    ism.set_reference_object(i);
    ism.set_anchor_object(-1);
    ism.set_parent(i - 1);
    for (int j = 0; j < 2; ++j) {
      v1::IsmMember& member = *ism.add_members();
      member.set_object(j + 1);
      for (int k = 0; k < 7 * poses; ++k) member.add_relations(seed + 0.001 * k);
      member.set_relation_count(poses);
    }
  }
  model.mutable_parameters()->set_bin_size(0.1 * seed);
  model.mutable_summary()->set_snapshot_count(seed);
  model.mutable_summary()->set_brief_report("seed " + std::to_string(seed));
  model.add_demonstration_ids("demo-00000000000000" + std::to_string(10 + seed % 90));
  return model;
}

v1::Job LearnJob(const std::string& category) {
  v1::Job job;
  job.set_category(category);
  job.mutable_request()->set_category(category);
  job.mutable_request()->set_strategy(v1::TOPOLOGY_STRATEGY_OPTIMIZED);
  job.mutable_request()->set_seed(42);
  return job;
}

v1::Environment Environment(const std::string& name, int seed) {
  v1::Environment environment;
  environment.set_name(name);
  v1::OccupancyMap& map = *environment.mutable_map();
  map.set_width(6);
  map.set_height(4);
  map.set_resolution(0.05 * seed);
  map.mutable_origin()->mutable_position()->set_x(-1.0 * seed);
  map.mutable_origin()->mutable_orientation()->set_w(1.0);
  std::string cells(6 * 4, '\0');
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<char>((seed + i) % 3 * 50);
  map.set_cells(cells);
  return environment;
}

v1::SearchSession Search(int seed) {
  v1::SearchSession session;
  session.add_categories("breakfast");
  session.set_environment("lab");
  session.set_environment_version(1);
  session.set_state(v1::SEARCH_ACTIVE);
  session.mutable_robot()->set_x(0.1 * seed);
  v1::ObjectObservation& cup = *session.add_found_objects();
  cup.set_type("Cup");
  cup.set_id("1");
  cup.mutable_pose()->mutable_orientation()->set_w(1.0);
  session.set_min_confidence(0.85);
  (*session.mutable_model_versions())["breakfast"] = 2;
  session.set_seed(static_cast<uint64_t>(seed));
  return session;
}

v1::StoredToken Token(int seed, v1::Role role) {
  v1::StoredToken token;
  token.mutable_token()->set_id("token-" + std::to_string(seed));
  token.mutable_token()->set_role(role);
  token.mutable_token()->set_namespace_("ns-" + std::to_string(seed));
  token.mutable_token()->set_description("robot " + std::to_string(seed));
  token.set_salt(std::string(16, static_cast<char>('a' + seed % 26)));
  token.set_key_sha256(std::string(32, static_cast<char>(seed)));
  return token;
}

v1::Demonstration WithoutSnapshots(v1::Demonstration demo) {
  demo.clear_snapshots();
  return demo;
}

}  // namespace sightline::storage::testing
