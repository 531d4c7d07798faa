#pragma once
// The non-finite doubles the tests feed to lvlin's checks, defined once for
// every test source (`using testing::kInf;`).
#include <limits>

namespace lvlin::testing {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace lvlin::testing
