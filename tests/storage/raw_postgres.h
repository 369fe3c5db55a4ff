#pragma once
// Direct access to a PostgreSQL store's database, behind the store's back:
// to check what the backend wrote and to damage it on purpose. Failures fail
// the current test.

#include <libpq-fe.h>

#include <string>
#include <vector>

namespace sightline::storage::testing {

class RawPostgres {
 public:
  // `url`: postgresql://user@host:port/database, as the store was opened with.
  explicit RawPostgres(const std::string& url);
  ~RawPostgres();
  RawPostgres(const RawPostgres&) = delete;
  RawPostgres& operator=(const RawPostgres&) = delete;

  // `sql` with $1, $2, ... bound to `params` (as text).
  void Exec(const std::string& sql, const std::vector<std::string>& params = {});
  // The first column of the first row of `sql` as text; "" without rows.
  std::string QueryText(const std::string& sql, const std::vector<std::string>& params = {});
  // Inverts one byte in the middle of the bytea `column` of the one row of
  // `table` matching `where` ($1, ... bound to `params`), as a failing disk
  // might.
  void FlipByte(const std::string& table, const std::string& column, const std::string& where,
                const std::vector<std::string>& params);

 private:
  // The result of `sql`, or null after a failed expectation.
  PGresult* Run(const std::string& sql, const std::vector<std::string>& params);

  PGconn* conn_ = nullptr;
};

}  // namespace sightline::storage::testing
