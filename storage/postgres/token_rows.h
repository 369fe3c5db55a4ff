#pragma once
// The token row writer PutToken and the import share.

#include "sightline/v1/store_export.pb.h"
#include "storage/postgres/connection.h"
#include "storage/status.h"

namespace sightline::storage::postgres {

// Inserts `token` as one row of `tokens`, its columns taken from it.
// ALREADY_EXISTS if its id is taken.
Status InsertTokenRow(Connection& db, const v1::StoredToken& token);

}  // namespace sightline::storage::postgres
