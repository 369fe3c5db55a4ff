#pragma once
// Small, distinct records to store. `seed` varies every number, so two
// records with different seeds have different content (and checksums).

#include <string>

#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/search.pb.h"
#include "sightline/v1/store_export.pb.h"

namespace sightline::storage::testing {

// `snapshots` snapshots of a cup (id "1"), a plate (id "1") and, in every
// second snapshot, a second cup (id "2"): object_count 3 from 2 snapshots on.
v1::Demonstration Demo(const std::string& category, int snapshots, int seed,
                       const std::string& idempotency_key = "");

// A two-ISM tree over three objects with `poses` relation poses per member.
v1::SceneModel Model(const std::string& name, int seed, int poses = 2);

// A learning request for `category`, as the Learn RPC would store it.
v1::Job LearnJob(const std::string& category);

// A 6 x 4 occupancy map named `name`; resolution, origin and cells vary
// with `seed`.
v1::Environment Environment(const std::string& name, int seed);

// An ACTIVE search for breakfast in environment "lab" with one found cup;
// the robot's position and the seed vary with `seed`.
v1::SearchSession Search(int seed);

// A token "token-<seed>" of `role` in namespace "ns-<seed>", with a salt and
// key hash that vary with `seed` (not a real hash: the store only keeps it).
v1::StoredToken Token(int seed, v1::Role role = v1::ROLE_ROBOT);

// The same message with its repeated snapshots removed, for comparing
// metadata.
v1::Demonstration WithoutSnapshots(v1::Demonstration demo);

}  // namespace sightline::storage::testing
