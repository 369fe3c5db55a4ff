#include "server/http_gateway.h"

#include <httplib.h>

#include "requests/http_transcoder.h"
#include "server/forwarded_call.h"
#include "server/rpc_interceptor.h"

namespace sightline::server {

namespace {

namespace pb = google::protobuf;

constexpr char kJson[] = "application/json";
constexpr char kJsonLines[] = "application/x-ndjson";

void ReplyError(httplib::Response& res, const grpc::Status& status) {
  res.status = requests::HttpStatusFor(status.error_code());
  res.set_content(requests::ErrorJson(status), kJson);
}

// The label /metrics counts a request under: its method for the API, else
// the fixed path, else "other" (unknown paths must not grow the series).
std::string RouteOf(const std::string& path) {
  if (path == "/healthz" || path == "/readyz" || path == "/metrics") return path;
  const pb::MethodDescriptor* method = nullptr;
  if (requests::ResolveHttpMethod(path, method).ok())
    return "/v1/" + method->service()->name() + "/" + method->name();
  return "other";
}

}  // namespace

HttpGateway::HttpGateway(std::shared_ptr<grpc::Channel> channel, Metrics& metrics,
                         std::function<bool()> ready, Options options)
    : channel_(std::move(channel)),
      metrics_(metrics),
      ready_(std::move(ready)),
      options_(std::move(options)) {
  if (options_.configure_tls) {
    http_ = std::make_unique<httplib::SSLServer>(options_.configure_tls);
  } else {
    http_ = std::make_unique<httplib::Server>();
  }
  Route();
}

HttpGateway::~HttpGateway() { Stop(); }

void HttpGateway::Route() {
  http_->new_task_queue = [threads = options_.threads] {
    return new httplib::ThreadPool(static_cast<size_t>(threads));
  };
  http_->set_payload_max_length(options_.max_body_bytes);
  // Headers and body go out as separate writes; with Nagle's algorithm the
  // second waits for the client's delayed ACK (~40 ms a request).
  http_->set_tcp_nodelay(true);
  http_->set_keep_alive_max_count(1000);
  http_->set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    metrics_.CountHttp(RouteOf(req.path), res.status);
  });
  // Errors httplib answers itself (unknown path, body too large, bad
  // request line) get the same JSON body as the API's own errors.
  http_->set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request& req,
                                                                       httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    const int status = res.status;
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
      ReplyError(res, {grpc::StatusCode::INVALID_ARGUMENT,
                       "request: not an HTTP request this server can read (HTTP " +
                           std::to_string(status) + "); a POST needs a body or Content-Length: 0"});
    }
    res.status = status;
    return httplib::Server::HandlerResponse::Handled;
  }));
  http_->set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        ReplyError(res, {grpc::StatusCode::INTERNAL, "the gateway failed on this request"});
      });

  http_->Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("{\"status\":\"ok\"}", kJson);
  });
  http_->Get("/readyz", [this](const httplib::Request&, httplib::Response& res) {
    const bool ready = ready_();
    res.status = ready ? 200 : 503;
    res.set_content(ready ? "{\"status\":\"ready\"}" : "{\"status\":\"not ready\"}", kJson);
  });
  http_->Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(metrics_.Render(), "text/plain; version=0.0.4");
  });

  auto stub = std::make_shared<grpc::GenericStub>(channel_);
  http_->Post(R"(/v1/[^/]+/[^/]+)", [stub, max_call = options_.max_call](
                                        const httplib::Request& req, httplib::Response& res) {
    const pb::MethodDescriptor* method = nullptr;
    if (auto s = requests::ResolveHttpMethod(req.path, method); !s.ok()) return ReplyError(res, s);
    std::vector<std::string> requests;
    if (auto s = requests::JsonToRequests(*method, req.body, requests); !s.ok())
      return ReplyError(res, s);

    ForwardedCall::Metadata metadata = {{kTransportMetadata, "http"}};
    if (req.has_header("Authorization"))
      metadata.emplace_back("authorization", req.get_header_value("Authorization"));
    auto call = std::make_shared<ForwardedCall>(*stub, requests::GrpcMethodName(*method), metadata,
                                                std::chrono::system_clock::now() + max_call);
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
      std::string json;
      if (auto s = requests::ResponseToJson(*method, first, json); !s.ok())
        return ReplyError(res, s);
      return res.set_content(json, kJson);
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

int HttpGateway::Start(std::string& error) {
  if (!http_->is_valid()) {
    error = "the HTTPS server could not be set up with the TLS certificate and key";
    return 0;
  }
  const size_t colon = options_.listen.rfind(':');
  if (colon == std::string::npos) {
    error = "--http-listen: expected host:port, got '" + options_.listen + "'";
    return 0;
  }
  std::string host = options_.listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  int port = 0;
  try {
    port = std::stoi(options_.listen.substr(colon + 1));
  } catch (const std::exception&) {
    port = -1;
  }
  if (port < 0 || port > 65535) {
    error = "--http-listen: bad port in '" + options_.listen + "'";
    return 0;
  }
  const int bound =
      port == 0 ? http_->bind_to_any_port(host) : (http_->bind_to_port(host, port) ? port : -1);
  if (bound <= 0) {
    error = "--http-listen: cannot listen on '" + options_.listen + "'";
    return 0;
  }
  serving_ = std::thread([this] { http_->listen_after_bind(); });
  return bound;
}

void HttpGateway::Stop() {
  if (!serving_.joinable()) return;
  http_->stop();
  serving_.join();
}

}  // namespace sightline::server
