#include "server/http_gateway.h"

#include <httplib.h>
#include <strings.h>

#include <algorithm>
#include <charconv>
#include <memory>
#include <nlohmann/json.hpp>
#include <string_view>

#include "requests/http_transcoder.h"
#include "requests/json_writer.h"
#include "server/console_assets.h"
#include "server/forwarded_call.h"
#include "server/http_admission.h"
#include "server/rpc_interceptor.h"

namespace sightline::server {

namespace {

namespace pb = google::protobuf;

constexpr char kJson[] = "application/json";
constexpr char kJsonLines[] = "application/x-ndjson";
constexpr char kApiPath[] = R"(/v1/[^/]+/[^/]+)";
constexpr char kConsolePath[] = R"(/|/console/.*)";
constexpr size_t kRequestsPerConnection = 1000;
// An answer this large (serialized) is written as JSON while it is
// serialized, in pieces, rather than held whole as JSON as well: a
// demonstration with its snapshots is hundreds of MB.
constexpr size_t kWholeAnswerBytes = 1 << 20;
constexpr size_t kJsonPiece = 64 << 10;
// How long a connection may wait for its first request, and between two.
constexpr std::chrono::milliseconds kFirstRequestWait{10'000};
constexpr std::chrono::milliseconds kKeepAlive{5'000};

// Each connection is served start to end on one thread (HttpListener), so
// these tell the connection loop of the request this thread answers now
// that the connection must not be reused (its body was refused unread, or
// the request could not be parsed), and how much of a refused body to read
// and discard first: closing on unread bytes resets the connection, and a
// client still sending would lose the answer.
thread_local bool close_after_response = false;
thread_local size_t drain_after_response = 0;

// What to discard of a refused body: what it declares, up to twice the
// limit; a chunked one, up to the limit. More is an attack, and is reset.
void DrainRefusedBody(const httplib::Request& req, size_t limit) {
  close_after_response = true;
  if (req.has_header("Transfer-Encoding")) {
    drain_after_response = limit;
    return;
  }
  size_t length = 0;
  const std::string value = req.get_header_value("Content-Length");
  const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), length);
  drain_after_response = error == std::errc() ? std::min(length, 2 * limit) : 0;
}

void ReplyError(httplib::Response& res, const grpc::Status& status) {
  res.status = requests::HttpStatusFor(status.error_code());
  res.set_content(requests::ErrorJson(status), kJson);
}

// The label /metrics counts a request under: its method for the API, else
// the fixed path, else "other" (unknown paths must not grow the series).
std::string RouteOf(const std::string& path) {
  if (path == "/healthz" || path == "/readyz" || path == "/metrics") return path;
  if (path == "/" || path.starts_with("/console/")) return "/console";
  const pb::MethodDescriptor* method = nullptr;
  if (requests::ResolveHttpMethod(path, method).ok())
    return "/v1/" + method->service()->name() + "/" + method->name();
  return "other";
}

// Writes a whole response where httplib never saw a request to answer.
void WriteAndClose(HttpStream& stream, int http_status, const char* reason,
                   const grpc::Status& status) {
  const std::string body = requests::ErrorJson(status);
  const std::string response = "HTTP/1.1 " + std::to_string(http_status) + " " + reason +
                               "\r\nContent-Type: application/json\r\nConnection: close\r\n"
                               "Content-Length: " +
                               std::to_string(body.size()) + "\r\n\r\n" + body;
  stream.write(response.data(), response.size());
}

std::string ErrorMessageFor(int status) {
  switch (status) {
    case 400:
      return "request: not an HTTP request this server can read";
    case 414:
      return "request: the request line is longer than this server reads";
    default:
      return "request: not an HTTP request this server can read (HTTP " + std::to_string(status) +
             ")";
  }
}

// Sends `body` as it is. httplib compresses a body or a chunked stream for
// a client that accepts it, brotli first, at quality 11: 0.6 s for a 320 kB
// PredictPoses answer that took 1 ms to compute, and seconds for three.js.
// A provider of known length it sends uncompressed. `owner` keeps the
// bytes alive until they are sent.
void SendAsIs(httplib::Response& res, std::string_view body, const std::string& type,
              std::shared_ptr<const std::string> owner = nullptr) {
  res.set_content_provider(body.size(), type,
                           [body, owner](size_t offset, size_t length, httplib::DataSink& sink) {
                             return sink.write(body.data() + offset, length);
                           });
}

// A large answer as JSON, written piece by piece as it is serialized from
// the parsed message (the serialized one is let go first), so the JSON is
// never held whole. What the piecewise writer leaves to protobuf's printer
// (found by a dry run, before anything is sent) is printed whole.
void SendInPieces(httplib::Response& res, const pb::MethodDescriptor& method, std::string answer) {
  std::unique_ptr<pb::Message> parsed;
  if (auto s = requests::ParseResponse(method, answer, parsed); !s.ok()) return ReplyError(res, s);
  std::string().swap(answer);
  std::shared_ptr<const pb::Message> message(std::move(parsed));
  if (!requests::WriteJsonInPieces(*message, kJsonPiece, [](std::string_view) { return true; })) {
    auto json = std::make_shared<std::string>();
    if (auto s = requests::MessageToJson(*message, *json); !s.ok()) return ReplyError(res, s);
    return SendAsIs(res, *json, kJson, json);
  }
  res.set_chunked_content_provider(kJson, [message](size_t, httplib::DataSink& sink) {
    const bool written =
        requests::WriteJsonInPieces(*message, kJsonPiece, [&](std::string_view piece) {
          return sink.is_writable() && sink.write(piece.data(), piece.size());
        });
    if (written) sink.done();
    return written;
  });
}

// The console's page at /, its files under /console/. The page runs only
// scripts and styles of this server (no inline code, no other site), and no
// other site may frame it (clickjacking). Files are revalidated by ETag, so
// a new server's console is never mixed with an old one's cached files.
void ServeConsole(const httplib::Request& req, httplib::Response& res) {
  const std::string_view wanted = req.path == "/" ? "/index.html" : std::string_view(req.path);
  const auto assets = ConsoleAssets();
  const auto asset = std::find_if(assets.begin(), assets.end(),
                                  [&](const ConsoleAsset& a) { return a.path == wanted; });
  if (asset == assets.end()) {
    ReplyError(
        res, {grpc::StatusCode::NOT_FOUND, "path: " + req.path + " is not a file of the console"});
    res.status = 404;
    return;
  }
  res.set_header("Cache-Control", "no-cache");
  res.set_header("ETag", std::string(asset->etag));
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("X-Frame-Options", "DENY");
  res.set_header("Content-Security-Policy",
                 "default-src 'self'; img-src 'self' data: blob:; object-src 'none'; "
                 "base-uri 'none'; form-action 'none'; frame-ancestors 'none'");
  if (req.get_header_value("If-None-Match") == asset->etag) {
    res.status = 304;
    return;
  }
  SendAsIs(res, asset->body, std::string(asset->content_type));
}

}  // namespace

// httplib's request parsing, routing and response writing, run by this
// gateway's own connection loop on its own streams.
class HttpGateway::Router : public httplib::Server {
 public:
  using httplib::Server::process_request;
  // httplib ends streamed (chunked) responses once its own listening socket
  // is gone. This gateway listens through HttpListener, so it marks
  // httplib's as there while serving, and gone when it stops.
  void SetServing(bool serving) { svr_sock_ = serving ? 0 : INVALID_SOCKET; }
};

HttpGateway::HttpGateway(std::shared_ptr<grpc::Channel> channel, Metrics& metrics,
                         std::function<Readiness()> ready, Options options)
    : channel_(std::move(channel)),
      metrics_(metrics),
      ready_(std::move(ready)),
      options_(std::move(options)),
      router_(std::make_unique<Router>()),
      listener_(
          options_.listener, [this](HttpStream& stream) { ServeConnection(stream); },
          [this] { metrics_.CountHttp("connection", 503); }) {
  Router& http = *router_;
  http.set_payload_max_length(options_.max_body_bytes);
  http.set_keep_alive_timeout(kKeepAlive.count() / 1000);
  http.set_keep_alive_max_count(kRequestsPerConnection);
  http.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    metrics_.CountHttp(RouteOf(req.path), res.status);
  });
  // Every request's head is checked before a handler runs or a body byte
  // is read; a refused body is never read, so its connection closes.
  const std::regex api(kApiPath);
  http.set_pre_routing_handler([this, api](const httplib::Request& req, httplib::Response& res) {
    const bool takes_body = req.method == "POST" && std::regex_match(req.path, api);
    const auto refusal = Admit(
        req, takes_body, {options_.max_body_bytes, options_.check_host, options_.allowed_hosts});
    if (!refusal) return httplib::Server::HandlerResponse::Unhandled;
    DrainRefusedBody(req, options_.max_body_bytes);
    ReplyError(res, refusal->status);
    res.status = refusal->http_status;
    return httplib::Server::HandlerResponse::Handled;
  });
  // Errors httplib answers itself (unknown path, body too large, bad
  // request line) get the same JSON body as the API's own errors.
  http.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request& req,
                                                                     httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    const int status = res.status;
    // httplib's own refusals: the connection's position in the stream is
    // not known to be at a request boundary.
    if (status != 404) close_after_response = true;
    const pb::MethodDescriptor* method = nullptr;
    if (status == 413) {
      ReplyError(res, {grpc::StatusCode::RESOURCE_EXHAUSTED,
                       "body: larger than the server's limit of " +
                           std::to_string(options_.max_body_bytes) + " bytes (--max-message-mb)"});
    } else if (status == 404 && requests::ResolveHttpMethod(req.path, method).ok()) {
      ReplyError(res, {grpc::StatusCode::UNIMPLEMENTED,
                       "method: " + req.method + " " + req.path + " takes POST"});
      res.set_header("Allow", "POST");
      res.status = 405;
      return httplib::Server::HandlerResponse::Handled;
    } else if (status == 404) {
      ReplyError(res, requests::ResolveHttpMethod(req.path, method));
    } else {
      ReplyError(res, {grpc::StatusCode::INVALID_ARGUMENT, ErrorMessageFor(status)});
    }
    res.status = status;
    return httplib::Server::HandlerResponse::Handled;
  }));
  http.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        close_after_response = true;
        ReplyError(res, {grpc::StatusCode::INTERNAL, "the gateway failed on this request"});
      });

  http.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("{\"status\":\"ok\"}", kJson);
  });
  http.Get("/readyz", [this](const httplib::Request&, httplib::Response& res) {
    const Readiness readiness = ready_();
    res.status = readiness.ready ? 200 : 503;
    nlohmann::ordered_json body = {{"status", readiness.ready ? "ready" : "not ready"}};
    if (!readiness.problems.empty()) body["problems"] = readiness.problems;
    res.set_content(body.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace),
                    kJson);
  });
  http.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(metrics_.Render(), "text/plain; version=0.0.4");
  });
  http.Get(kConsolePath, ServeConsole);

  auto stub = std::make_shared<grpc::GenericStub>(channel_);
  http.Post(kApiPath, [stub, max_call = options_.max_call, max_body = options_.max_body_bytes,
                       counted = options_.counted_fields](const httplib::Request& req,
                                                          httplib::Response& res,
                                                          const httplib::ContentReader& read_body) {
    const pb::MethodDescriptor* method = nullptr;
    if (auto s = requests::ResolveHttpMethod(req.path, method); !s.ok()) {
      close_after_response = true;
      return ReplyError(res, s);
    }
    // Read in pieces as they are decoded (Content-Encoding), so the limit
    // holds for the decoded size and a compressed or chunked body cannot
    // grow past it.
    std::string body;
    bool too_large = false;
    const bool complete = read_body([&](const char* data, size_t size) {
      if (size > max_body - body.size()) {
        too_large = true;
        return false;
      }
      body.append(data, size);
      return true;
    });
    if (too_large || !complete) {
      DrainRefusedBody(req, max_body);
      ReplyError(res, too_large ? grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                               "body: larger than the server's limit of " +
                                                   std::to_string(max_body) +
                                                   " bytes once decoded (--max-message-mb)")
                                : grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                               "body: could not be read whole: cut short, too "
                                               "slow, not valid chunked framing (CRLF line "
                                               "ends), or not valid in its Content-Encoding"));
      res.status = too_large ? 413 : 400;
      return;
    }
    std::vector<std::string> requests;
    if (auto s = requests::JsonToRequests(*method, body, counted, requests); !s.ok())
      return ReplyError(res, s);

    ForwardedCall::Metadata metadata = {{kTransportMetadata, "http"},
                                        {kClientAddressMetadata, req.remote_addr}};
    if (req.has_header("Authorization"))
      metadata.emplace_back("authorization", req.get_header_value("Authorization"));
    const auto deadline = std::chrono::system_clock::now() + max_call;
    if (!method->client_streaming() && !method->server_streaming()) {
      std::string answer;
      if (auto s = ForwardUnary(*stub, requests::GrpcMethodName(*method), metadata, deadline,
                                requests.front(), answer);
          !s.ok())
        return ReplyError(res, s);
      if (answer.size() >= kWholeAnswerBytes) return SendInPieces(res, *method, std::move(answer));
      auto json = std::make_shared<std::string>();
      if (auto s = requests::ResponseToJson(*method, answer, *json); !s.ok())
        return ReplyError(res, s);
      return SendAsIs(res, *json, kJson, json);
    }
    auto call = std::make_shared<ForwardedCall>(*stub, requests::GrpcMethodName(*method), metadata,
                                                deadline);
    for (const std::string& request : requests) {
      if (!call->Write(request)) break;
    }
    call->WritesDone();
    std::string first;
    const bool answered = call->Read(first);
    if (!method->server_streaming() || !answered) {
      const grpc::Status status = call->Finish();
      if (!status.ok()) return ReplyError(res, status);
      if (!answered) {
        if (method->server_streaming()) return res.set_content("", kJsonLines);
        return ReplyError(res, {grpc::StatusCode::INTERNAL, "the server sent no answer"});
      }
      auto json = std::make_shared<std::string>();
      if (auto s = requests::ResponseToJson(*method, first, *json); !s.ok())
        return ReplyError(res, s);
      return SendAsIs(res, *json, kJson, json);
    }
    // A stream of answers: one JSON object per line as they come; an error
    // after the first answer ends the stream with {"error": {...}}.
    res.set_chunked_content_provider(kJsonLines, [call, method, next = std::move(first)](
                                                     size_t, httplib::DataSink& sink) mutable {
      auto send = [&](const std::string& line) {
        return sink.is_writable() && sink.write(line.data(), line.size());
      };
      bool open = true;
      do {
        std::string json;
        if (auto s = requests::ResponseToJson(*method, next, json); !s.ok()) {
          call->Cancel();
          send("{\"error\":" + requests::ErrorJson(s) + "}\n");
          open = false;
          break;
        }
        open = send(json + "\n");
      } while (open && call->Read(next));
      if (!open) {
        call->Cancel();
        call->Finish();
        sink.done();
        return true;
      }
      if (const grpc::Status status = call->Finish(); !status.ok()) {
        send("{\"error\":" + requests::ErrorJson(status) + "}\n");
      }
      sink.done();
      return true;
    });
  });
}

HttpGateway::~HttpGateway() { Stop(); }

int HttpGateway::Start(std::string& error) {
  router_->SetServing(true);
  return listener_.Start(error);
}

void HttpGateway::Stop() {
  router_->SetServing(false);
  listener_.Stop();
}

void HttpGateway::ServeConnection(HttpStream& stream) {
  for (size_t served = 0; served < kRequestsPerConnection; ++served) {
    switch (stream.ReadHead(served == 0 ? kFirstRequestWait : kKeepAlive)) {
      case HttpStream::Head::kClosed:
        return;
      case HttpStream::Head::kTimedOut:
        metrics_.CountHttp("other", 408);
        return WriteAndClose(stream, 408, "Request Timeout",
                             {grpc::StatusCode::DEADLINE_EXCEEDED,
                              "request: its head (request line and headers) did not arrive "
                              "within the server's time limit"});
      case HttpStream::Head::kTooLarge:
        metrics_.CountHttp("other", 431);
        return WriteAndClose(stream, 431, "Request Header Fields Too Large",
                             {grpc::StatusCode::RESOURCE_EXHAUSTED,
                              "request: its head (request line and headers) is larger than the "
                              "server reads"});
      case HttpStream::Head::kMalformed:
        metrics_.CountHttp("other", 400);
        return WriteAndClose(
            stream, 400, "Bad Request",
            {grpc::StatusCode::INVALID_ARGUMENT, "request: " + stream.malformed()});
      case HttpStream::Head::kRead:
        break;
    }
    close_after_response = false;
    drain_after_response = 0;
    bool client_closes = false;
    const bool last = served + 1 == kRequestsPerConnection;
    const bool written =
        router_->process_request(stream, last, client_closes, [&stream](httplib::Request& req) {
          // Called once the head is read: a body httplib decodes as chunked
          // (its own test of the header) is checked as it is read.
          if (strcasecmp(req.get_header_value("Transfer-Encoding").c_str(), "chunked") == 0)
            stream.CheckChunkFraming();
        });
    if (drain_after_response > 0) stream.Discard(drain_after_response);
    if (!written || client_closes || close_after_response) return;
  }
}

}  // namespace sightline::server
