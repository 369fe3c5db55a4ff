#pragma once
// The demonstration row reader the demonstration queries and the export share.

#include "sightline/v1/demonstration.pb.h"
#include "storage/postgres/connection.h"
#include "storage/status.h"

namespace sightline::storage::postgres {

// A row of (id, category, source, idempotency_key, object_types,
// snapshot_count, object_count, sha256, created_at_us, namespace,
// snapshots): the demonstration as GetDemonstration(namespace, id, true)
// returns it, its snapshots checked against the stored sha256.
StatusOr<v1::Demonstration> ReadDemonstrationWithSnapshots(const Result& rows, int row);

}  // namespace sightline::storage::postgres
