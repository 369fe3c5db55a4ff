#pragma once
// sightline admin check: whether a store is whole. After a crash (SIGKILL,
// power loss) a store must hold either the state before a write or the
// state after it; this finds any record that is neither.

#include <functional>

#include "sightline/v1/store_export.pb.h"
#include "storage/model_store.h"
#include "storage/status.h"

namespace sightline::storage {

// The backend's own check (ModelStore::CheckIntegrity), then every record as
// an export reads it (one consistent snapshot; checksums verified) against
// the rules an import applies (CheckImportRecord), and across records: each
// name's version counter at least its newest stored version, no version
// without its counter. OK, or DATA_LOSS naming the first record that fails.
// `seen` gets every record checked, for counting.
Status CheckStore(ModelStore& store, const std::function<void(const v1::StoreRecord&)>& seen);

}  // namespace sightline::storage
