#pragma once
// The progress bar `learn` draws on stderr while it waits for a job.

#include <ostream>
#include <string>

#include "sightline/v1/model.pb.h"

namespace sightline::cli {

// On a terminal the bar is redrawn in place with '\r'; anywhere else (a log
// file, a pipe) each change becomes one line, and unchanged progress prints
// nothing.
class ProgressDisplay {
 public:
  ProgressDisplay(std::ostream& out, bool terminal) : out_(out), terminal_(terminal) {}
  void Show(const v1::JobProgress& progress);
  // Ends the line a terminal bar is drawn on.
  void Close();

 private:
  std::ostream& out_;
  bool terminal_;
  std::string last_;
};

}  // namespace sightline::cli
