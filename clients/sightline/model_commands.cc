// `learn`, `job`, `models`, `model`, `delete-model`.

#include <unistd.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include "clients/sightline/commands.h"
#include "clients/sightline/dot.h"
#include "clients/sightline/learn_arguments.h"
#include "clients/sightline/print.h"
#include "clients/sightline/progress.h"
#include "clients/sightline/validators.h"
#include "sightline/v1/model.grpc.pb.h"

namespace sightline::cli {
namespace {

struct ModelOptions {
  LearnArguments learn;
  bool no_wait = false;
  std::string job_id;
  std::string name;  // the model's
  std::int64_t version = 0;
  bool dot = false;
};

bool Finished(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

v1::Job GetJob(Session& session, v1::ModelService::Stub& stub, const std::string& id) {
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::GetJobRequest request;
  request.set_id(id);
  v1::Job job;
  if (const auto status = stub.GetJob(&context, request, &job); !status.ok())
    throw RpcError(status);
  return job;
}

// One WatchJob stream: updates `job` and draws its progress until the job
// ends or the stream does. Returns how the stream ended and whether the
// server sent anything.
struct Watched {
  grpc::Status status;
  bool answered = false;
};
Watched WatchOnce(Session& session, v1::ModelService::Stub& stub, v1::Job& job,
                  ProgressDisplay* display) {
  grpc::ClientContext context;
  session.SetDeadline(context, /*bounded=*/false);
  v1::WatchJobRequest request;
  request.set_id(job.id());
  auto reader = stub.WatchJob(&context, request);
  Watched watched;
  v1::Job update;
  while (!Finished(job.state()) && reader->Read(&update)) {
    job = update;
    watched.answered = true;
    if (display != nullptr) display->Show(job.progress());
  }
  // The server ends the stream after the final state; do not wait for that.
  if (Finished(job.state())) context.TryCancel();
  watched.status = reader->Finish();
  return watched;
}

// Follows the job until it ends, drawing its progress on stderr. A watch
// the server ends with UNAVAILABLE (it shuts down, or the job has not
// changed for --watch-idle-seconds) is watched again at once, and a
// replica that does not answer is tried a few more times, a while apart.
v1::Job WaitForJob(Session& session, v1::ModelService::Stub& stub, v1::Job job) {
  constexpr int kUnansweredWatches = 4;  // waiting 1, 2, 4 and 8 s before each
  // With --json only a person at a terminal wants the bar.
  const bool terminal = isatty(STDERR_FILENO) == 1;
  const bool show = terminal || !session.options.json;
  ProgressDisplay display(std::cerr, terminal);
  if (show) display.Show(job.progress());

  Watched watched;
  for (int unanswered = 0; !Finished(job.state());) {
    watched = WatchOnce(session, stub, job, show ? &display : nullptr);
    if (Finished(job.state()) || watched.status.error_code() != grpc::StatusCode::UNAVAILABLE)
      break;
    unanswered = watched.answered ? 0 : unanswered + 1;
    if (unanswered > kUnansweredWatches) break;
    if (unanswered > 0) std::this_thread::sleep_for(std::chrono::seconds(1 << (unanswered - 1)));
  }
  if (show) display.Close();
  if (Finished(job.state())) return job;
  if (!watched.status.ok()) {
    CommandError error = RpcError(watched.status);
    throw CommandError(error.exit_code(), error.code(),
                       "waiting for job " + job.id() + ": " + error.what());
  }
  // The stream ended cleanly but early; the job itself has the last word.
  job = GetJob(session, stub, job.id());
  if (!Finished(job.state())) {
    throw CommandError(kExitServerError, "UNKNOWN",
                       "WatchJob ended while job " + job.id() + " is " +
                           v1::JobState_Name(job.state()) + "; see `sightline job " + job.id() +
                           "`");
  }
  return job;
}

void Learn(Session& session, const ModelOptions& options) {
  const v1::LearnRequest request = MakeLearnRequest(options.learn);
  auto stub = v1::ModelService::NewStub(session.Channel());
  v1::Job job;
  {
    grpc::ClientContext context;
    session.SetDeadline(context);
    if (const auto status = stub->Learn(&context, request, &job); !status.ok())
      throw RpcError(status);
  }
  if (options.no_wait) {
    std::cout << (session.options.json ? ToJson(job)
                                       : "started " + job.id() + "\n" + FormatJob(job));
    return;
  }

  job = WaitForJob(session, *stub, std::move(job));
  if (session.options.json) std::cout << ToJson(job);
  if (job.state() == v1::JOB_STATE_SUCCEEDED) {
    if (!session.options.json) {
      std::cout << "learned " << job.category() << " version " << job.model_version() << " ("
                << job.id() << ")\n"
                << FormatLearnSummary(job.summary());
    }
    return;
  }
  const std::string code = job.state() == v1::JOB_STATE_CANCELLED
                               ? "CANCELLED"
                               : StatusCodeName(static_cast<grpc::StatusCode>(job.error_code()));
  CommandError error(kExitJobFailed, code,
                     "job " + job.id() + " " +
                         (job.state() == v1::JOB_STATE_CANCELLED ? "cancelled" : "failed") +
                         (job.error_message().empty() ? "" : ": " + job.error_message()));
  if (session.options.json) error.set_json_printed();
  throw error;
}

void ShowJob(Session& session, const ModelOptions& options) {
  auto stub = v1::ModelService::NewStub(session.Channel());
  const v1::Job job = GetJob(session, *stub, options.job_id);
  std::cout << (session.options.json ? ToJson(job) : FormatJob(job));
}

void CancelJob(Session& session, const ModelOptions& options) {
  auto stub = v1::ModelService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::CancelJobRequest request;
  request.set_id(options.job_id);
  v1::Job job;
  if (const auto status = stub->CancelJob(&context, request, &job); !status.ok())
    throw RpcError(status);
  std::cout << (session.options.json ? ToJson(job) : FormatJob(job));
}

void ListModels(Session& session, const ModelOptions& options) {
  auto stub = v1::ModelService::NewStub(session.Channel());
  v1::ListModelsResponse all;
  v1::ListModelsRequest request;
  request.set_name(options.name);
  request.set_page_size(1000);
  do {
    grpc::ClientContext context;
    session.SetDeadline(context);
    v1::ListModelsResponse page;
    if (const auto status = stub->ListModels(&context, request, &page); !status.ok())
      throw RpcError(status);
    for (auto& model : *page.mutable_models()) *all.add_models() = std::move(model);
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  std::cout << (session.options.json
                    ? ToJson(all)
                    : FormatModelTable({all.models().begin(), all.models().end()}));
}

void ShowModel(Session& session, const ModelOptions& options) {
  // Each is the one stdout document; they cannot both be.
  if (options.dot && session.options.json)
    throw CommandError(kExitUsage, "INVALID_INPUT", "--dot and --json exclude each other");
  auto stub = v1::ModelService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::GetModelRequest request;
  request.set_name(options.name);
  request.set_version(options.version);
  request.set_view(v1::MODEL_VIEW_BASIC);
  v1::SceneModel model;
  if (const auto status = stub->GetModel(&context, request, &model); !status.ok())
    throw RpcError(status);
  if (options.dot) {
    std::cout << FormatModelDot(model);
  } else {
    std::cout << (session.options.json ? ToJson(model) : FormatModel(model));
  }
}

void DeleteModel(Session& session, const ModelOptions& options) {
  auto stub = v1::ModelService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::DeleteModelRequest request;
  request.set_name(options.name);
  request.set_version(options.version);
  v1::DeleteModelResponse response;
  if (const auto status = stub->DeleteModel(&context, request, &response); !status.ok()) {
    throw RpcError(status);
  }
  if (session.options.json) {
    std::cout << ToJson(response);
  } else {
    std::cout << "deleted " << options.name << ": " << response.deleted_versions()
              << (response.deleted_versions() == 1 ? " version" : " versions") << "\n";
  }
}

CLI::App* AddCommand(CLI::App& app, Session& session, const std::string& name,
                     const std::string& description, std::shared_ptr<ModelOptions> options,
                     void (*run)(Session&, const ModelOptions&)) {
  auto* command = app.add_subcommand(name, description);
  command->callback([&session, name, options, run] {
    session.command = name;
    session.action = [&session, options, run] { run(session, *options); };
  });
  return command;
}

}  // namespace

void AddModelCommands(CLI::App& app, Session& session) {
  auto options = std::make_shared<ModelOptions>();

  auto* learn = AddCommand(app, session, "learn",
                           "Learn a new model version of a category from all its demonstrations",
                           options, Learn);
  AddLearnArguments(*learn, options->learn);
  learn->add_flag("--no-wait", options->no_wait, "print the started job and return at once");

  // `job ID` shows one, `job cancel ID` cancels one.
  auto* job =
      app.add_subcommand("job", "Show a learning job (job ID), or cancel one (job cancel ID)");
  job->add_option("ID", options->job_id, "job id (job-…)");
  auto* cancel = job->add_subcommand(
      "cancel",
      "Cancel a queued or running learning job: it stops within a second, writing nothing");
  cancel->add_option("ID", options->job_id, "job id (job-…)")->required();
  cancel->callback([&session, options] {
    session.command = "job cancel";
    session.action = [&session, options] { CancelJob(session, *options); };
  });
  job->callback([&session, options, cancel] {
    if (cancel->parsed()) return;
    if (options->job_id.empty()) throw CLI::RequiredError("ID");
    session.command = "job";
    session.action = [&session, options] { ShowJob(session, *options); };
  });

  AddCommand(app, session, "models",
             "List the newest version of every model, or all versions of NAME", options, ListModels)
      ->add_option("NAME", options->name, "model name (= scene category)");

  auto* model = AddCommand(app, session, "model",
                           "Show a model: objects, topology, ISM tree, summary; or --dot", options,
                           ShowModel);
  model->add_option("NAME", options->name, "model name (= scene category)")->required();
  model->add_option("--version", options->version, "version (default: the newest)")
      ->check(Positive());
  model->add_flag("--dot", options->dot,
                  "print the topology and the ISM tree as one Graphviz graph (dot -Tsvg)");

  auto* remove = AddCommand(app, session, "delete-model",
                            "Delete one version or every version of a model", options, DeleteModel);
  remove->add_option("NAME", options->name, "model name (= scene category)")->required();
  remove->add_option("--version", options->version, "only this version (default: every version)")
      ->check(Positive());
}

}  // namespace sightline::cli
