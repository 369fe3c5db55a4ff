#include "storage/sqlite/migrations.h"

#include <string>

#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {
namespace {

// Timestamps are INTEGER microseconds since the Unix epoch (UTC); protobuf
// columns hold deterministic serializations.
constexpr Migration kMigrations[] = {
    {1, "demonstrations, models, jobs", R"sql(
CREATE TABLE demonstrations (
  seq             INTEGER PRIMARY KEY AUTOINCREMENT,  -- upload order, the paging key
  id              TEXT NOT NULL UNIQUE,
  category        TEXT NOT NULL,
  source          TEXT NOT NULL,
  idempotency_key TEXT UNIQUE,     -- NULL when the upload had none
  object_types    BLOB NOT NULL,   -- v1.Demonstration with only object_types set
  snapshot_count  INTEGER NOT NULL,
  object_count    INTEGER NOT NULL,
  sha256          TEXT NOT NULL,   -- hex SHA-256 of `snapshots`
  created_at_us   INTEGER NOT NULL,
  snapshots       BLOB NOT NULL    -- v1.SnapshotBatch
);
CREATE INDEX demonstrations_by_category ON demonstrations (category, seq);

CREATE TABLE models (
  name          TEXT NOT NULL,
  version       INTEGER NOT NULL CHECK (version > 0),
  created_at_us INTEGER NOT NULL,
  sha256        TEXT NOT NULL,     -- hex SHA-256 of `bytes`
  bytes         BLOB NOT NULL,     -- v1.SceneModel without sha256 and created_at
  PRIMARY KEY (name, version)
);

CREATE TABLE jobs (
  seq            INTEGER PRIMARY KEY AUTOINCREMENT,  -- creation order, the paging key
  id             TEXT NOT NULL UNIQUE,
  category       TEXT NOT NULL,
  state          INTEGER NOT NULL,  -- v1.JobState number
  worker         TEXT,              -- the holder while RUNNING, else NULL
  lease_until_us INTEGER,           -- while RUNNING, else NULL
  job            BLOB NOT NULL,     -- v1.Job; agrees with the columns above
  created_at_us  INTEGER NOT NULL,
  updated_at_us  INTEGER NOT NULL
);
CREATE INDEX jobs_by_state ON jobs (state, seq);
CREATE INDEX jobs_by_category ON jobs (category, seq);
CREATE INDEX jobs_by_worker ON jobs (worker) WHERE worker IS NOT NULL;
)sql"},
    // Version 1 numbered a new model version MAX(version) + 1, so deleting the
    // newest version handed its number out again. The counter outlives every
    // delete. It is seeded from the surviving rows: numbers deleted before
    // this upgrade left no trace and cannot be reserved.
    {2, "per-name model version counter", R"sql(
CREATE TABLE model_names (
  name         TEXT PRIMARY KEY,
  last_version INTEGER NOT NULL CHECK (last_version > 0)  -- highest ever assigned
) WITHOUT ROWID;
INSERT INTO model_names (name, last_version)
  SELECT name, MAX(version) FROM models GROUP BY name;
)sql"},
    // Environments are versioned like models, with their own counter from the
    // start. A map can be 25 MB: listings and metadata reads take `header`
    // and never touch `map`, which is last so SQLite need not read its pages.
    // Search sessions are rewritten on every detection report; `revision`
    // lets a write check that nobody else wrote in between.
    {3, "environments, search sessions", R"sql(
CREATE TABLE environments (
  name          TEXT NOT NULL,
  version       INTEGER NOT NULL CHECK (version > 0),
  created_at_us INTEGER NOT NULL,
  sha256        TEXT NOT NULL,     -- hex SHA-256 of `map`
  header        BLOB NOT NULL,     -- v1.OccupancyMap without cells
  map           BLOB NOT NULL,     -- v1.OccupancyMap
  PRIMARY KEY (name, version)
);

CREATE TABLE environment_names (
  name         TEXT PRIMARY KEY,
  last_version INTEGER NOT NULL CHECK (last_version > 0)  -- highest ever assigned
) WITHOUT ROWID;

CREATE TABLE search_sessions (
  id            TEXT PRIMARY KEY,
  revision      INTEGER NOT NULL CHECK (revision > 0),
  state         INTEGER NOT NULL,  -- v1.SearchState number
  created_at_us INTEGER NOT NULL,
  updated_at_us INTEGER NOT NULL,
  body          BLOB NOT NULL      -- v1.SearchSession; agrees with the columns above
);
CREATE INDEX search_sessions_by_update ON search_sessions (updated_at_us);
)sql"},
    // Access tokens. `body` is the v1.StoredToken (with the salted key hash,
    // never the key); the columns beside it are for listing and for an
    // operator's SELECT.
    {4, "access tokens", R"sql(
CREATE TABLE tokens (
  seq           INTEGER PRIMARY KEY AUTOINCREMENT,  -- creation order, the paging key
  id            TEXT NOT NULL UNIQUE,
  namespace     TEXT NOT NULL,
  role          INTEGER NOT NULL,  -- v1.Role number
  created_at_us INTEGER NOT NULL,
  revoked_at_us INTEGER,           -- NULL while valid
  body          BLOB NOT NULL      -- v1.StoredToken; agrees with the columns above
);
)sql"},
    // Namespaces. Names, versions and idempotency keys become per namespace,
    // so the tables keyed by them are rebuilt (SQLite cannot change a key in
    // place); the others gain a column. Every existing row goes to 'default',
    // the namespace of a server without auth. The demonstrations' AUTOINCREMENT
    // counter is carried over, so a sequence number is never handed out twice.
    {5, "namespaces", R"sql(
CREATE TABLE demonstrations_new (
  seq             INTEGER PRIMARY KEY AUTOINCREMENT,
  id              TEXT NOT NULL UNIQUE,
  namespace       TEXT NOT NULL,
  category        TEXT NOT NULL,
  source          TEXT NOT NULL,
  idempotency_key TEXT,
  object_types    BLOB NOT NULL,
  snapshot_count  INTEGER NOT NULL,
  object_count    INTEGER NOT NULL,
  sha256          TEXT NOT NULL,
  created_at_us   INTEGER NOT NULL,
  snapshots       BLOB NOT NULL,
  UNIQUE (namespace, idempotency_key)
);
INSERT INTO demonstrations_new
  SELECT seq, id, 'default', category, source, idempotency_key, object_types, snapshot_count,
         object_count, sha256, created_at_us, snapshots
  FROM demonstrations;
DELETE FROM sqlite_sequence WHERE name = 'demonstrations_new';
INSERT INTO sqlite_sequence (name, seq)
  SELECT 'demonstrations_new', seq FROM sqlite_sequence WHERE name = 'demonstrations';
DROP TABLE demonstrations;
ALTER TABLE demonstrations_new RENAME TO demonstrations;
CREATE INDEX demonstrations_by_category ON demonstrations (namespace, category, seq);
CREATE INDEX demonstrations_by_namespace ON demonstrations (namespace, seq);

CREATE TABLE models_new (
  namespace     TEXT NOT NULL,
  name          TEXT NOT NULL,
  version       INTEGER NOT NULL CHECK (version > 0),
  created_at_us INTEGER NOT NULL,
  sha256        TEXT NOT NULL,
  bytes         BLOB NOT NULL,     -- v1.SceneModel without sha256, created_at, namespace
  PRIMARY KEY (namespace, name, version)
);
INSERT INTO models_new
  SELECT 'default', name, version, created_at_us, sha256, bytes FROM models;
DROP TABLE models;
ALTER TABLE models_new RENAME TO models;

CREATE TABLE model_names_new (
  namespace    TEXT NOT NULL,
  name         TEXT NOT NULL,
  last_version INTEGER NOT NULL CHECK (last_version > 0),
  PRIMARY KEY (namespace, name)
) WITHOUT ROWID;
INSERT INTO model_names_new SELECT 'default', name, last_version FROM model_names;
DROP TABLE model_names;
ALTER TABLE model_names_new RENAME TO model_names;

CREATE TABLE environments_new (
  namespace     TEXT NOT NULL,
  name          TEXT NOT NULL,
  version       INTEGER NOT NULL CHECK (version > 0),
  created_at_us INTEGER NOT NULL,
  sha256        TEXT NOT NULL,
  header        BLOB NOT NULL,
  map           BLOB NOT NULL,
  PRIMARY KEY (namespace, name, version)
);
INSERT INTO environments_new
  SELECT 'default', name, version, created_at_us, sha256, header, map FROM environments;
DROP TABLE environments;
ALTER TABLE environments_new RENAME TO environments;

CREATE TABLE environment_names_new (
  namespace    TEXT NOT NULL,
  name         TEXT NOT NULL,
  last_version INTEGER NOT NULL CHECK (last_version > 0),
  PRIMARY KEY (namespace, name)
) WITHOUT ROWID;
INSERT INTO environment_names_new SELECT 'default', name, last_version FROM environment_names;
DROP TABLE environment_names;
ALTER TABLE environment_names_new RENAME TO environment_names;

ALTER TABLE jobs ADD COLUMN namespace TEXT NOT NULL DEFAULT 'default';
DROP INDEX jobs_by_category;
CREATE INDEX jobs_by_category ON jobs (namespace, category, seq);
CREATE INDEX jobs_by_namespace ON jobs (namespace, seq);

ALTER TABLE search_sessions ADD COLUMN namespace TEXT NOT NULL DEFAULT 'default';
)sql"},
    // The detector noise a robot's token declares (v1.Token.detector_noise),
    // for an operator's SELECT; NULL where the token declares none.
    {6, "token detector noise", R"sql(
ALTER TABLE tokens ADD COLUMN position_noise_m REAL;  -- metres
ALTER TABLE tokens ADD COLUMN angle_noise_deg REAL;   -- degrees
)sql"},
    // StartSearch counts a namespace's active sessions (--max-sessions).
    {7, "active search sessions index", R"sql(
CREATE INDEX search_sessions_by_state ON search_sessions (state, namespace);
)sql"},
    // When each namespace last had a job claimed: ClaimJob serves the
    // namespace waiting longest first.
    {8, "job turns", R"sql(
CREATE TABLE job_turns (
  namespace     TEXT PRIMARY KEY,
  last_claim_us INTEGER NOT NULL
) WITHOUT ROWID;
)sql"},
    // The environment version a session was started on, so pruning old
    // versions keeps those of active sessions. NULL for sessions started
    // before: their versions are not kept for them.
    {9, "search session environments", R"sql(
ALTER TABLE search_sessions ADD COLUMN environment TEXT;
ALTER TABLE search_sessions ADD COLUMN environment_version INTEGER;
)sql"},
};

StatusOr<int64_t> CurrentVersion(Connection& db) {
  Statement query = db.Prepare("SELECT COALESCE(MAX(version), 0) FROM schema_version");
  SIGHTLINE_ASSIGN_OR_RETURN(bool row, query.Step());
  return row ? query.Int(0) : 0;
}

}  // namespace

std::span<const Migration> Migrations() { return kMigrations; }

Status Migrate(Connection& db) {
  Transaction txn(db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // Another program's database is left alone rather than given our tables.
  {
    Statement tables = db.Prepare(
        "SELECT group_concat(name, ', '), SUM(name = 'schema_version') FROM sqlite_master "
        "WHERE type = 'table' AND name NOT LIKE 'sqlite_%'");
    SIGHTLINE_ASSIGN_OR_RETURN(const bool row, tables.Step());
    if (row && !tables.Text(0).empty() && tables.Int(1) == 0) {
      return Status(Code::kFailedPrecondition, "sqlite: not a Sightline store: it has tables (" +
                                                   tables.Text(0).substr(0, 200) +
                                                   ") but no schema_version");
    }
  }
  SIGHTLINE_RETURN_IF_ERROR(db.Exec(R"sql(
CREATE TABLE IF NOT EXISTS schema_version (
  version       INTEGER PRIMARY KEY,
  description   TEXT NOT NULL,
  applied_at_us INTEGER NOT NULL
))sql"));

  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t current, CurrentVersion(db));
  const int newest = kMigrations[std::size(kMigrations) - 1].version;
  SIGHTLINE_RETURN_IF_ERROR(CheckSchemaVersion(current, newest));

  for (const Migration& migration : kMigrations) {
    if (migration.version <= current) continue;
    Status applied = db.Exec(std::string(migration.sql));
    if (!applied.ok()) return MigrationFailed(migration.version, applied);
    Statement record = db.Prepare(
        "INSERT INTO schema_version (version, description, applied_at_us) VALUES (?1, ?2, ?3)");
    record.Bind(1, int64_t{migration.version}).Bind(2, migration.description).Bind(3, NowMicros());
    SIGHTLINE_RETURN_IF_ERROR(record.Run());
  }
  return txn.Commit();
}

}  // namespace sightline::storage::sqlite
