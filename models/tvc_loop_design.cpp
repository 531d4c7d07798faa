#include "models/tvc_loop_design.h"

namespace lvlin {

TvcLoopParams DesignTvcLoop(double omega, double zeta, double mass, double load_stiffness,
                            double load_damping, bool integral) {
  TvcLoopParams loop;
  const double p = integral ? load_stiffness / (2.0 * zeta * omega * mass) : 0.0;
  loop.rate_gain = mass * (2.0 * zeta * omega + p) - load_damping;
  loop.position_gain = (mass * (omega * omega + 2.0 * zeta * omega * p) - load_stiffness) / loop.rate_gain;
  loop.integral_gain = mass * omega * omega * p / loop.rate_gain;
  return loop;
}

}  // namespace lvlin
