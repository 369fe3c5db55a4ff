#include "storage/postgres/connection.h"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <iterator>
#include <optional>

#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

// SQLSTATE classes and codes (PostgreSQL manual, appendix A) as the codes the
// server answers with.
Code CodeFor(std::string_view sqlstate) {
  if (sqlstate.starts_with("08")) return Code::kUnavailable;  // connection exception
  if (sqlstate == "57P01" || sqlstate == "57P02" || sqlstate == "57P03")
    return Code::kUnavailable;                         // the server shuts down or is starting
  if (sqlstate == "57014") return Code::kUnavailable;  // statement timeout
  if (sqlstate == "53300") return Code::kUnavailable;  // too many connections
  if (sqlstate == "40001" || sqlstate == "40P01") return Code::kAborted;  // retry
  if (sqlstate == "23505") return Code::kAlreadyExists;
  if (sqlstate.starts_with("22"))
    return Code::kInvalidArgument;                         // data exception: bad bytes, too long
  if (sqlstate == "54000") return Code::kInvalidArgument;  // program limit: too large
  return Code::kInternal;
}

std::string Trimmed(const char* text) {
  std::string out = text != nullptr ? text : "";
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

}  // namespace

Params& Params::Text(std::string_view value) {
  // Binary format, which for text is the bytes themselves: an embedded NUL
  // is refused by the server instead of cutting the value short.
  values_.emplace_back(value);
  null_.push_back(false);
  lengths_.push_back(static_cast<int>(value.size()));
  formats_.push_back(1);
  return *this;
}

Params& Params::Int(int64_t value) {
  // As text: the server parses it into whatever integer type the column has.
  values_.emplace_back(std::to_string(value));
  null_.push_back(false);
  lengths_.push_back(0);
  formats_.push_back(0);
  return *this;
}

Params& Params::Double(double value) {
  // The shortest text that reads back as the same double.
  char text[32];
  const auto end = std::to_chars(std::begin(text), std::end(text), value).ptr;
  values_.emplace_back(text, end);
  null_.push_back(false);
  lengths_.push_back(0);
  formats_.push_back(0);
  return *this;
}

Params& Params::Bytes(std::string_view value) {
  values_.emplace_back(value);
  null_.push_back(false);
  lengths_.push_back(static_cast<int>(value.size()));
  formats_.push_back(1);
  return *this;
}

Params& Params::Null() {
  values_.emplace_back();
  null_.push_back(true);
  lengths_.push_back(0);
  formats_.push_back(0);
  return *this;
}

std::vector<const char*> Params::Values() const {
  std::vector<const char*> values;
  values.reserve(values_.size());
  for (size_t i = 0; i < values_.size(); ++i)
    values.push_back(null_[i] ? nullptr : values_[i].data());
  return values;
}

std::string Result::Bytes(int row, int column) const {
  const char* value = PQgetvalue(result_.get(), row, column);
  return std::string(value, static_cast<size_t>(PQgetlength(result_.get(), row, column)));
}

int64_t Result::Int(int row, int column) const {
  // Binary integers are big-endian, of the column type's width.
  const auto* bytes =
      reinterpret_cast<const unsigned char*>(PQgetvalue(result_.get(), row, column));
  const int length = PQgetlength(result_.get(), row, column);
  uint64_t value = 0;
  for (int i = 0; i < length; ++i) value = (value << 8) | bytes[i];
  if (length == 8) return static_cast<int64_t>(value);
  if (length == 4) return static_cast<int32_t>(static_cast<uint32_t>(value));
  if (length == 2) return static_cast<int16_t>(static_cast<uint16_t>(value));
  return 0;  // NULL
}

bool Result::Bool(int row, int column) const {
  return PQgetlength(result_.get(), row, column) == 1 &&
         *PQgetvalue(result_.get(), row, column) != 0;
}

int Result::Affected() const {
  const char* tuples = PQcmdTuples(result_.get());
  return tuples != nullptr && *tuples != '\0' ? std::atoi(tuples) : 0;
}

StatusOr<std::unique_ptr<Connection>> Connection::Open(const std::string& conninfo,
                                                       int statement_timeout_ms) {
  // Our defaults come before the URL, so the URL (and then PG* environment
  // variables, which libpq applies to what is still unset) may override them.
  const std::string options = "-c statement_timeout=" + std::to_string(statement_timeout_ms);
  // A connection attempt (to a hung server: the kernel accepts, nobody
  // answers) waits no longer than a statement's answer, within libpq's
  // 2 s minimum and 5 s.
  const int answer_s = statement_timeout_ms > 0 ? statement_timeout_ms / 1000 + 1 : 5;
  const std::string connect_timeout = std::to_string(std::clamp(answer_s, 2, 5));
  const char* keywords[] = {"connect_timeout", "fallback_application_name", "dbname", "options",
                            nullptr};
  const char* values[] = {connect_timeout.c_str(), "sightline", conninfo.c_str(), options.c_str(),
                          nullptr};
  PGconn* conn = PQconnectdbParams(keywords, values, /*expand_dbname=*/1);
  if (conn == nullptr) return Status(Code::kUnavailable, "postgresql: out of memory");
  if (PQstatus(conn) != CONNECTION_OK) {
    Status error(Code::kUnavailable,
                 "postgresql: cannot connect: " + Trimmed(PQerrorMessage(conn)));
    PQfinish(conn);
    return error;
  }
  // libpq prints server notices ("relation ... already exists, skipping")
  // to stderr by default, which would interleave with our JSON log.
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);
  // Non-blocking, so that no send waits for a server that stopped reading.
  if (PQsetnonblocking(conn, 1) != 0) {
    Status error(Code::kUnavailable, "postgresql: " + Trimmed(PQerrorMessage(conn)));
    PQfinish(conn);
    return error;
  }
  const auto answer_timeout = statement_timeout_ms > 0
                                  ? std::chrono::milliseconds(statement_timeout_ms + 1000)
                                  : std::chrono::milliseconds(0);
  return std::unique_ptr<Connection>(new Connection(conn, answer_timeout));
}

bool Connection::WaitFor(short events, std::chrono::steady_clock::time_point deadline) const {
  while (true) {
    int wait_ms = -1;
    if (answer_timeout_.count() > 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      wait_ms = static_cast<int>(left.count());
    }
    pollfd fd{.fd = PQsocket(conn_), .events = events, .revents = 0};
    const int ready = poll(&fd, 1, wait_ms);
    if (ready > 0) return true;
    if (ready == 0) return false;
    if (errno != EINTR) return true;  // the next libpq call reports the error
  }
}

Status Connection::GiveUp(std::string_view sql) {
  PQfinish(conn_);
  conn_ = nullptr;
  timed_out_ = true;
  const std::string statement(sql.substr(0, sql.find_first_of(" \n")));
  return Status(Code::kUnavailable, "postgresql: " + statement + ": no answer within " +
                                        std::to_string(answer_timeout_.count()) +
                                        " ms (--store-timeout + 1 s): the database may be hung");
}

StatusOr<Result> Connection::Await(std::string_view sql) {
  const auto deadline = std::chrono::steady_clock::now() + answer_timeout_;
  while (true) {
    const int flushed = PQflush(conn_);
    if (flushed == 0) break;
    if (flushed < 0) return ErrorOf(nullptr, sql);
    // Reading too, as libpq asks: the server may answer before it has read all.
    if (!WaitFor(POLLOUT | POLLIN, deadline)) return GiveUp(sql);
    if (PQconsumeInput(conn_) == 0) return ErrorOf(nullptr, sql);
  }
  std::optional<Result> answer;
  while (true) {
    while (PQisBusy(conn_) == 1) {
      if (!WaitFor(POLLIN, deadline)) return GiveUp(sql);
      if (PQconsumeInput(conn_) == 0) return ErrorOf(nullptr, sql);
    }
    PGresult* next = PQgetResult(conn_);
    if (next == nullptr) break;
    const bool kept_failed = answer && PQresultStatus(answer->raw()) != PGRES_COMMAND_OK &&
                             PQresultStatus(answer->raw()) != PGRES_TUPLES_OK;
    if (kept_failed)
      PQclear(next);
    else
      answer.emplace(next);
  }
  if (!answer) return ErrorOf(nullptr, sql);
  return std::move(*answer);
}

Status Connection::ErrorOf(const PGresult* result, std::string_view sql) const {
  if (!Healthy()) {
    return Status(Code::kUnavailable,
                  "postgresql: connection lost: " + Trimmed(PQerrorMessage(conn_)));
  }
  const char* sqlstate = result != nullptr ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
  const std::string detail =
      Trimmed(result != nullptr ? PQresultErrorMessage(result) : PQerrorMessage(conn_));
  const std::string statement(sql.substr(0, sql.find_first_of(" \n")));
  return Status(sqlstate != nullptr ? CodeFor(sqlstate) : Code::kUnavailable,
                "postgresql: " + statement + ": " + detail);
}

StatusOr<Result> Connection::Exec(std::string_view sql, const Params& params) {
  auto [it, inserted] = prepared_.try_emplace(std::string(sql), "");
  if (inserted) {
    const std::string name = "s" + std::to_string(prepared_.size());
    StatusOr<Result> prepared =
        PQsendPrepare(conn_, name.c_str(), it->first.c_str(), 0, nullptr) == 1
            ? Await(sql)
            : StatusOr<Result>(ErrorOf(nullptr, sql));
    if (!prepared.ok() || PQresultStatus(prepared->raw()) != PGRES_COMMAND_OK) {
      Status error = prepared.ok() ? ErrorOf(prepared->raw(), sql) : prepared.status();
      prepared_.erase(it);
      return error;
    }
    it->second = name;
  }
  const std::vector<const char*> values = params.Values();
  if (PQsendQueryPrepared(conn_, it->second.c_str(), params.size(), values.data(),
                          params.Lengths().data(), params.Formats().data(),
                          /*resultFormat=*/1) != 1)
    return ErrorOf(nullptr, sql);
  SIGHTLINE_ASSIGN_OR_RETURN(Result result, Await(sql));
  const ExecStatusType status = PQresultStatus(result.raw());
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    return ErrorOf(result.raw(), sql);
  }
  return result;
}

Status Connection::ExecScript(const std::string& sql) {
  if (PQsendQuery(conn_, sql.c_str()) != 1) return ErrorOf(nullptr, sql);
  SIGHTLINE_ASSIGN_OR_RETURN(const Result result, Await(sql));
  const ExecStatusType status = PQresultStatus(result.raw());
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    return ErrorOf(result.raw(), sql);
  }
  return Status::Ok();
}

Transaction::~Transaction() {
  if (open_) (void)db_.ExecScript("ROLLBACK");
}

Status Transaction::Begin() {
  SIGHTLINE_RETURN_IF_ERROR(db_.ExecScript("BEGIN"));
  open_ = true;
  return Status::Ok();
}

Status Transaction::Commit() {
  // COMMIT of a transaction a failed statement aborted "succeeds" as a
  // rollback; that must not pass for a commit.
  if (PQtransactionStatus(db_.raw()) == PQTRANS_INERROR) {
    return Status(Code::kInternal, "postgresql: commit of a transaction that already failed");
  }
  open_ = false;
  return db_.ExecScript("COMMIT");
}

}  // namespace sightline::storage::postgres
