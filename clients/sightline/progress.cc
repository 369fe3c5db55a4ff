#include "clients/sightline/progress.h"

#include "clients/sightline/print.h"

namespace sightline::cli {

void ProgressDisplay::Show(const v1::JobProgress& progress) {
  const std::string line = FormatProgress(progress);
  if (line == last_) return;
  if (terminal_) {
    // Blank out what a longer previous line leaves behind.
    const std::size_t pad = last_.size() > line.size() ? last_.size() - line.size() : 0;
    out_ << '\r' << line << std::string(pad, ' ') << std::flush;
  } else {
    out_ << line << '\n' << std::flush;
  }
  last_ = line;
}

void ProgressDisplay::Close() {
  if (terminal_ && !last_.empty()) out_ << '\n' << std::flush;
  last_.clear();
}

}  // namespace sightline::cli
