#pragma once
// The progress bar `learn` draws on stderr while it waits for a job.

#include <optional>
#include <ostream>
#include <string>

#include "sightline/v1/model.pb.h"

namespace sightline::cli {

// On a terminal the bar is redrawn in place with '\r' whenever its text
// changes. Anywhere else (a log file, a pipe) a line is printed only when
// the stage, the iteration or the integer percent changes: a search reports
// every evaluation, which would flood a log.
class ProgressDisplay {
 public:
  ProgressDisplay(std::ostream& out, bool terminal) : out_(out), terminal_(terminal) {}
  void Show(const v1::JobProgress& progress);
  // Ends the line a terminal bar is drawn on.
  void Close();

 private:
  struct Step {
    std::string stage;
    int iteration = 0;
    int percent = 0;
    friend bool operator==(const Step&, const Step&) = default;
  };

  std::ostream& out_;
  bool terminal_;
  std::string last_;               // the line drawn last
  std::optional<Step> last_step_;  // its step, off a terminal
};

}  // namespace sightline::cli
