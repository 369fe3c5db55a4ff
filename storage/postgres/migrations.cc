#include "storage/postgres/migrations.h"

#include <string>

#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

// Key of the advisory lock migrations hold: "sightlin" in ASCII, so it does
// not collide with another application's lock on a shared server by chance.
constexpr int64_t kMigrationLock = 0x7369676874'6c696eLL;

// The same tables as the SQLite backend (storage/sqlite/migrations.cc: its
// migrations 1–3 are version 1 here, its 4 is 2, its 5 is 3), with PostgreSQL
// types: timestamps are BIGINT microseconds since the Unix epoch, protobuf
// columns hold deterministic serializations.
constexpr Migration kMigrations[] = {
    {1, "demonstrations, models, jobs, environments, search sessions", R"sql(
CREATE TABLE demonstrations (
  seq             BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,  -- upload order, the paging key
  id              TEXT COLLATE "C" NOT NULL UNIQUE,
  category        TEXT COLLATE "C" NOT NULL,
  source          TEXT COLLATE "C" NOT NULL,
  idempotency_key TEXT COLLATE "C" UNIQUE,     -- NULL when the upload had none
  object_types    BYTEA NOT NULL,  -- v1.Demonstration with only object_types set
  snapshot_count  INTEGER NOT NULL,
  object_count    INTEGER NOT NULL,
  sha256          TEXT COLLATE "C" NOT NULL,   -- hex SHA-256 of `snapshots`
  created_at_us   BIGINT NOT NULL,
  snapshots       BYTEA NOT NULL   -- v1.SnapshotBatch
);
CREATE INDEX demonstrations_by_category ON demonstrations (category, seq);

CREATE TABLE models (
  name          TEXT COLLATE "C" NOT NULL,
  version       BIGINT NOT NULL CHECK (version > 0),
  created_at_us BIGINT NOT NULL,
  sha256        TEXT COLLATE "C" NOT NULL,     -- hex SHA-256 of `bytes`
  bytes         BYTEA NOT NULL,    -- v1.SceneModel without sha256 and created_at
  PRIMARY KEY (name, version)
);

-- The highest version ever assigned per name: numbers outlive deletes.
CREATE TABLE model_names (
  name         TEXT COLLATE "C" PRIMARY KEY,
  last_version BIGINT NOT NULL CHECK (last_version > 0)
);

CREATE TABLE jobs (
  seq            BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,  -- creation order, the paging key
  id             TEXT COLLATE "C" NOT NULL UNIQUE,
  category       TEXT COLLATE "C" NOT NULL,
  state          INTEGER NOT NULL,  -- v1.JobState number
  worker         TEXT COLLATE "C",              -- the holder while RUNNING, else NULL
  lease_until_us BIGINT,            -- while RUNNING, else NULL
  job            BYTEA NOT NULL,    -- v1.Job; agrees with the columns above
  created_at_us  BIGINT NOT NULL,
  updated_at_us  BIGINT NOT NULL
);
CREATE INDEX jobs_by_state ON jobs (state, seq);
CREATE INDEX jobs_by_category ON jobs (category, seq);
CREATE INDEX jobs_by_worker ON jobs (worker) WHERE worker IS NOT NULL;

CREATE TABLE environments (
  name          TEXT COLLATE "C" NOT NULL,
  version       BIGINT NOT NULL CHECK (version > 0),
  created_at_us BIGINT NOT NULL,
  sha256        TEXT COLLATE "C" NOT NULL,     -- hex SHA-256 of `map`
  header        BYTEA NOT NULL,    -- v1.OccupancyMap without cells
  map           BYTEA NOT NULL,    -- v1.OccupancyMap
  PRIMARY KEY (name, version)
);
-- Maps are compressed protobuf already; TOAST compression would only cost.
ALTER TABLE environments ALTER COLUMN map SET STORAGE EXTERNAL;

CREATE TABLE environment_names (
  name         TEXT COLLATE "C" PRIMARY KEY,
  last_version BIGINT NOT NULL CHECK (last_version > 0)
);

CREATE TABLE search_sessions (
  id            TEXT COLLATE "C" PRIMARY KEY,
  revision      BIGINT NOT NULL CHECK (revision > 0),
  state         INTEGER NOT NULL,  -- v1.SearchState number
  created_at_us BIGINT NOT NULL,
  updated_at_us BIGINT NOT NULL,
  body          BYTEA NOT NULL     -- v1.SearchSession; agrees with the columns above
);
CREATE INDEX search_sessions_by_update ON search_sessions (updated_at_us);
)sql"},
    // SQLite's migration 4.
    {2, "access tokens", R"sql(
CREATE TABLE tokens (
  seq           BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,  -- creation order, the paging key
  id            TEXT COLLATE "C" NOT NULL UNIQUE,
  namespace     TEXT COLLATE "C" NOT NULL,
  role          INTEGER NOT NULL,  -- v1.Role number
  created_at_us BIGINT NOT NULL,
  revoked_at_us BIGINT,            -- NULL while valid
  body          BYTEA NOT NULL     -- v1.StoredToken; agrees with the columns above
);
)sql"},
    // SQLite's migration 5. Rows stored before namespaces belong to the
    // default one; the column then loses its default, so a write that forgets
    // the namespace fails instead of landing there. Names and versions are
    // counted per namespace; ids of demonstrations, jobs and sessions stay
    // unique across the store.
    {3, "namespaces", R"sql(
ALTER TABLE demonstrations ADD COLUMN namespace TEXT COLLATE "C" NOT NULL DEFAULT 'default';
ALTER TABLE models ADD COLUMN namespace TEXT COLLATE "C" NOT NULL DEFAULT 'default';
ALTER TABLE model_names ADD COLUMN namespace TEXT COLLATE "C" NOT NULL DEFAULT 'default';
ALTER TABLE jobs ADD COLUMN namespace TEXT COLLATE "C" NOT NULL DEFAULT 'default';
ALTER TABLE environments ADD COLUMN namespace TEXT COLLATE "C" NOT NULL DEFAULT 'default';
ALTER TABLE environment_names ADD COLUMN namespace TEXT COLLATE "C" NOT NULL DEFAULT 'default';
ALTER TABLE search_sessions ADD COLUMN namespace TEXT COLLATE "C" NOT NULL DEFAULT 'default';
ALTER TABLE demonstrations ALTER COLUMN namespace DROP DEFAULT;
ALTER TABLE models ALTER COLUMN namespace DROP DEFAULT;
ALTER TABLE model_names ALTER COLUMN namespace DROP DEFAULT;
ALTER TABLE jobs ALTER COLUMN namespace DROP DEFAULT;
ALTER TABLE environments ALTER COLUMN namespace DROP DEFAULT;
ALTER TABLE environment_names ALTER COLUMN namespace DROP DEFAULT;
ALTER TABLE search_sessions ALTER COLUMN namespace DROP DEFAULT;

-- An idempotency key is looked up in its namespace only.
ALTER TABLE demonstrations DROP CONSTRAINT demonstrations_idempotency_key_key;
ALTER TABLE demonstrations ADD CONSTRAINT demonstrations_namespace_idempotency_key_key
  UNIQUE (namespace, idempotency_key);  -- NULLs (no key) still do not collide

-- Names and versions are per namespace; the keys keep their names.
ALTER TABLE models DROP CONSTRAINT models_pkey;
ALTER TABLE models ADD CONSTRAINT models_pkey PRIMARY KEY (namespace, name, version);
ALTER TABLE model_names DROP CONSTRAINT model_names_pkey;
ALTER TABLE model_names ADD CONSTRAINT model_names_pkey PRIMARY KEY (namespace, name);
ALTER TABLE environments DROP CONSTRAINT environments_pkey;
ALTER TABLE environments ADD CONSTRAINT environments_pkey PRIMARY KEY (namespace, name, version);
ALTER TABLE environment_names DROP CONSTRAINT environment_names_pkey;
ALTER TABLE environment_names ADD CONSTRAINT environment_names_pkey PRIMARY KEY (namespace, name);

-- Category listings are within a namespace.
DROP INDEX demonstrations_by_category;
CREATE INDEX demonstrations_by_category ON demonstrations (namespace, category, seq);
DROP INDEX jobs_by_category;
CREATE INDEX jobs_by_category ON jobs (namespace, category, seq);
CREATE INDEX demonstrations_by_namespace ON demonstrations (namespace, seq);
CREATE INDEX jobs_by_namespace ON jobs (namespace, seq);
)sql"},
    // SQLite's migration 6.
    {4, "token detector noise", R"sql(
ALTER TABLE tokens ADD COLUMN position_noise_m DOUBLE PRECISION;  -- metres
ALTER TABLE tokens ADD COLUMN angle_noise_deg DOUBLE PRECISION;   -- degrees
)sql"},
    // StartSearch counts a namespace's active sessions (--max-sessions).
    {5, "active search sessions index", R"sql(
CREATE INDEX search_sessions_by_state ON search_sessions (state, namespace);
)sql"},
    // When each namespace last had a job claimed: ClaimJob serves the
    // namespace waiting longest first.
    {6, "job turns", R"sql(
CREATE TABLE job_turns (
  namespace     TEXT PRIMARY KEY,
  last_claim_us BIGINT NOT NULL
);
)sql"},
    // The environment version a session was started on, so pruning old
    // versions keeps those of active sessions. NULL for sessions started
    // before: their versions are not kept for them.
    {7, "search session environments", R"sql(
ALTER TABLE search_sessions ADD COLUMN environment TEXT;
ALTER TABLE search_sessions ADD COLUMN environment_version BIGINT;
)sql"},
};

}  // namespace

std::span<const Migration> Migrations() { return kMigrations; }

Status Migrate(Connection& db) {
  Transaction txn(db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // Held until the transaction ends; a second replica waits here and then
  // finds the schema current.
  SIGHTLINE_RETURN_IF_ERROR(
      db.Exec("SELECT pg_advisory_xact_lock($1)", Params().Int(kMigrationLock)).status());
  SIGHTLINE_RETURN_IF_ERROR(db.ExecScript(R"sql(
CREATE TABLE IF NOT EXISTS schema_version (
  version       INTEGER PRIMARY KEY,
  description   TEXT COLLATE "C" NOT NULL,
  applied_at_us BIGINT NOT NULL
))sql"));
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result current_row,
      db.Exec("SELECT COALESCE(MAX(version), 0)::bigint FROM schema_version"));
  const int64_t current = current_row.Int(0, 0);
  const int newest = kMigrations[std::size(kMigrations) - 1].version;
  SIGHTLINE_RETURN_IF_ERROR(CheckSchemaVersion(current, newest));
  for (const Migration& migration : kMigrations) {
    if (migration.version <= current) continue;
    Status applied = db.ExecScript(std::string(migration.sql));
    if (!applied.ok()) return MigrationFailed(migration.version, applied);
    SIGHTLINE_RETURN_IF_ERROR(
        db.Exec("INSERT INTO schema_version (version, description, applied_at_us)"
                " VALUES ($1, $2, $3)",
                Params().Int(migration.version).Text(migration.description).Int(NowMicros()))
            .status());
  }
  return txn.Commit();
}

}  // namespace sightline::storage::postgres
