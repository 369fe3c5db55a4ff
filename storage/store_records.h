#pragma once
// Whole-store records (sightline/v1/store_export.proto) as every backend
// imports them: what a record must satisfy, and the bytes it is stored as,
// computed here once so that a store moved between backends keeps every
// checksum and every byte.

#include <cstdint>
#include <string>
#include <string_view>

#include "sightline/v1/store_export.pb.h"
#include "storage/records.h"
#include "storage/status.h"

namespace sightline::storage {

// What an import accepts: a data record (not header or trailer) with its id
// or name (CheckName), positive versions, counters and revisions, a known
// job or session state, and stored checksums that agree with the content
// (DATA_LOSS otherwise: the file was damaged). Messages start with
// "record <index> (<what>)", index counting from 1 in the file.
Status CheckImportRecord(const v1::StoreRecord& record, int64_t index);

// The namespace an imported record goes to: the one it names, or
// kDefaultNamespace for a record exported before namespaces existed.
std::string ImportedNamespace(std::string_view recorded);

// A search session's body: the message with its revision and timestamps,
// as UpdateSearch stores it.
StatusOr<std::string> SearchBodyOf(const v1::SearchSession& session);

}  // namespace sightline::storage
