#include "clients/sightline/progress.h"

#include "clients/sightline/print.h"

namespace sightline::cli {

void ProgressDisplay::Show(const v1::JobProgress& progress) {
  const std::string line = FormatProgress(progress);
  if (terminal_) {
    if (line == last_) return;
    // Blank out what a longer previous line leaves behind.
    const std::size_t pad = last_.size() > line.size() ? last_.size() - line.size() : 0;
    out_ << '\r' << line << std::string(pad, ' ') << std::flush;
  } else {
    const Step step{progress.stage(), progress.iteration(), ProgressPercent(progress)};
    if (step == last_step_) return;
    out_ << line << '\n' << std::flush;
    last_step_ = step;
  }
  last_ = line;
}

void ProgressDisplay::Close() {
  if (terminal_ && !last_.empty()) out_ << '\n' << std::flush;
  last_.clear();
  last_step_.reset();
}

}  // namespace sightline::cli
