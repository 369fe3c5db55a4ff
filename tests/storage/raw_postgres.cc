#include "raw_postgres.h"

#include <gtest/gtest.h>

namespace sightline::storage::testing {

RawPostgres::RawPostgres(const std::string& url) {
  conn_ = PQconnectdb(url.c_str());
  EXPECT_EQ(PQstatus(conn_), CONNECTION_OK) << url << ": " << PQerrorMessage(conn_);
}

RawPostgres::~RawPostgres() { PQfinish(conn_); }

PGresult* RawPostgres::Run(const std::string& sql, const std::vector<std::string>& params) {
  if (PQstatus(conn_) != CONNECTION_OK) return nullptr;  // reported by the constructor
  std::vector<const char*> values;
  for (const std::string& param : params) values.push_back(param.c_str());
  PGresult* result = PQexecParams(conn_, sql.c_str(), static_cast<int>(values.size()), nullptr,
                                  values.data(), nullptr, nullptr, /*resultFormat=*/0);
  const ExecStatusType status = PQresultStatus(result);
  if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return result;
  ADD_FAILURE() << sql << ": " << PQresultErrorMessage(result);
  PQclear(result);
  return nullptr;
}

void RawPostgres::Exec(const std::string& sql, const std::vector<std::string>& params) {
  PQclear(Run(sql, params));
}

std::string RawPostgres::QueryText(const std::string& sql, const std::vector<std::string>& params) {
  PGresult* result = Run(sql, params);
  std::string text;
  if (result != nullptr && PQntuples(result) > 0 && !PQgetisnull(result, 0, 0)) {
    text = PQgetvalue(result, 0, 0);
  }
  PQclear(result);
  return text;
}

void RawPostgres::FlipByte(const std::string& table, const std::string& column,
                           const std::string& where, const std::vector<std::string>& params) {
  // As RawSqlite::FlipByte: every bit of the byte at length / 2 inverted.
  // set_byte fails on an empty value ("index 0 out of valid range").
  const std::string middle = "length(" + column + ") / 2";
  PGresult* result =
      Run("UPDATE " + table + " SET " + column + " = set_byte(" + column + ", " + middle +
              ", get_byte(" + column + ", " + middle + ") # 255) WHERE " + where,
          params);
  if (result == nullptr) return;
  EXPECT_STREQ(PQcmdTuples(result), "1") << "rows in " << table << " where " << where;
  PQclear(result);
}

}  // namespace sightline::storage::testing
