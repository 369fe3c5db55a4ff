#pragma once
// One libpq connection as every Sightline store uses it: parameterized
// statements prepared once per connection, binary results, SQLSTATEs turned
// into storage codes, and the transaction all writes go through.

#include <libpq-fe.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "storage/status.h"

namespace sightline::storage::postgres {

// Statement parameters, in $1, $2, ... order. Numbers go as text (the
// server casts them to the column's type); text and bytes as their bytes.
class Params {
 public:
  Params& Text(std::string_view value);
  Params& Int(int64_t value);
  Params& Double(double value);  // finite
  Params& Bytes(std::string_view value);
  Params& Null();

  int size() const { return static_cast<int>(values_.size()); }
  std::vector<const char*> Values() const;
  const std::vector<int>& Lengths() const { return lengths_; }
  const std::vector<int>& Formats() const { return formats_; }

 private:
  std::vector<std::string> values_;
  std::vector<bool> null_;
  std::vector<int> lengths_;
  std::vector<int> formats_;
};

// The rows of one statement, in binary format. Column accessors expect the
// SQL types they are named after (text/varchar, int2/int4/int8, bytea).
class Result {
 public:
  explicit Result(PGresult* result) : result_(result, &PQclear) {}

  int rows() const { return PQntuples(result_.get()); }
  bool IsNull(int row, int column) const { return PQgetisnull(result_.get(), row, column) != 0; }
  std::string Text(int row, int column) const { return Bytes(row, column); }
  std::string Bytes(int row, int column) const;
  int64_t Int(int row, int column) const;
  bool Bool(int row, int column) const;
  // Rows an INSERT, UPDATE or DELETE changed.
  int Affected() const;

  const PGresult* raw() const { return result_.get(); }

 private:
  std::unique_ptr<PGresult, decltype(&PQclear)> result_;
};

// Not thread-safe: the pool hands a connection to one thread at a time.
class Connection {
 public:
  // `conninfo` is a libpq URL or key=value string; `statement_timeout_ms`
  // bounds every statement (0: none): the server cancels it then, and this
  // side waits a second more for the answer before it gives the connection
  // up (a hung server, or a stopped one, never answers). UNAVAILABLE if the
  // server cannot be reached or refuses the login.
  static StatusOr<std::unique_ptr<Connection>> Open(const std::string& conninfo,
                                                    int statement_timeout_ms);

  ~Connection() { PQfinish(conn_); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Runs one parameterized statement, prepared on first use.
  StatusOr<Result> Exec(std::string_view sql, const Params& params = {});

  // Runs SQL text of one or more statements without parameters (migrations).
  Status ExecScript(const std::string& sql);

  // False once the connection to the server is lost, or was given up
  // because the server did not answer in time; the pool then drops it.
  bool Healthy() const { return PQstatus(conn_) == CONNECTION_OK; }
  // Whether the connection was given up because the server did not answer.
  bool TimedOut() const { return timed_out_; }
  // Healthy(), after reading what the server sent meanwhile without
  // blocking: a server that restarted closed the socket, and that is seen
  // here instead of failing the next statement.
  bool Alive() { return PQconsumeInput(conn_) == 1 && Healthy(); }
  bool InTransaction() const { return PQtransactionStatus(conn_) != PQTRANS_IDLE; }

  PGconn* raw() { return conn_; }

 private:
  Connection(PGconn* conn, std::chrono::milliseconds answer_timeout)
      : conn_(conn), answer_timeout_(answer_timeout) {}
  Status ErrorOf(const PGresult* result, std::string_view sql) const;
  // After a PQsend*: sends what is queued and collects the answer, the
  // first failed result of a script or else its last, within
  // answer_timeout_; on timeout the connection is closed.
  StatusOr<Result> Await(std::string_view sql);
  // Waits until the socket is ready for `events` or `deadline`; false on
  // timeout.
  bool WaitFor(short events, std::chrono::steady_clock::time_point deadline) const;
  Status GiveUp(std::string_view sql);

  PGconn* conn_;
  std::chrono::milliseconds answer_timeout_;  // 0: none
  bool timed_out_ = false;
  std::unordered_map<std::string, std::string> prepared_;  // SQL text -> statement name
};

// BEGIN on Begin(), rolled back on destruction unless Commit() succeeded.
// READ COMMITTED: writers that read-then-write lock the rows they depend on
// (FOR UPDATE, INSERT ... ON CONFLICT, advisory locks).
class Transaction {
 public:
  explicit Transaction(Connection& db) : db_(db) {}
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  Status Begin();
  Status Commit();

 private:
  Connection& db_;
  bool open_ = false;
};

}  // namespace sightline::storage::postgres
