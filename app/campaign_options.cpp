// MonteCarloOptions::Validate (app/montecarlo.h): the campaign's own
// options, apart from the pipeline in app/montecarlo.cpp that uses them.
#include <string>

#include "app/montecarlo.h"
#include "lib/option_check.h"

namespace lvlin {

std::string MonteCarloOptions::Validate() const {
  return OptionCheck()
      .AtLeast("jobs", jobs, 0)
      .AtLeast("shard.count", static_cast<double>(shard.count), 1)
      .InClosed("shard.index", static_cast<double>(shard.index), 1, static_cast<double>(shard.count))
      .message();
}

}  // namespace lvlin
