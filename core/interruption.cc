#include "core/interruption.h"

#include <algorithm>
#include <limits>

namespace sightline::core {

double Interruption::SecondsLeft() const {
  if (deadline_ == Clock::time_point::max()) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double>(deadline_ - Clock::now()).count();
}

Interruption Interruption::Until(Clock::time_point deadline) const {
  return Interruption(stop_, std::min(deadline_, deadline));
}

}  // namespace sightline::core
