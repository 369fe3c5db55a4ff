#pragma once
// SQLite result codes as storage Status values.

#include <sqlite3.h>

#include <string_view>

#include "storage/status.h"

namespace sightline::storage::sqlite {

// The Status for a failed SQLite call: busy, locked and I/O errors are
// UNAVAILABLE (retrying later may work), a unique-key violation is
// ALREADY_EXISTS, a foreign-key violation ABORTED, a corrupt file DATA_LOSS.
// The message names `context` and SQLite's own explanation.
Status SqliteError(int rc, sqlite3* db, std::string_view context);

}  // namespace sightline::storage::sqlite
