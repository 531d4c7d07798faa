#include "analysis/pole_classification.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace lvlin {

std::string ToString(PoleSide side) {
  switch (side) {
    case PoleSide::kStable: return "stable";
    case PoleSide::kUnstable: return "unstable";
    case PoleSide::kNearAxis: return "within round-off of the imaginary axis";
  }
  return "?";
}

int PoleClassification::Count(PoleSide side, double slow_limit_rad_s) const {
  int count = 0;
  for (const ClassifiedPole& p : poles) {
    if (p.side == side && !(std::abs(p.value) < slow_limit_rad_s)) ++count;
  }
  return count;
}

Eigen::VectorXcd PoleClassification::Values() const {
  Eigen::VectorXcd v(size());
  for (int i = 0; i < size(); ++i) v(i) = poles[i].value;
  return v;
}

PoleClassification ClassifyPoles(const Eigen::VectorXcd& values, const Eigen::VectorXd& rcond,
                                 double balanced_norm_1) {
  if (values.size() != rcond.size()) {
    throw std::invalid_argument("ClassifyPoles: " + std::to_string(values.size()) +
                                " eigenvalues but " + std::to_string(rcond.size()) +
                                " condition numbers");
  }
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  PoleClassification out;
  out.balanced_norm_1 = balanced_norm_1;
  out.poles.resize(values.size());
  const double bound = PoleClassification::kRoundoffFactor * kEps * balanced_norm_1;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    ClassifiedPole& p = out.poles[i];
    p.value = values(i);
    p.rcond = rcond(i);
    p.roundoff_radius = p.rcond > 0.0 ? bound / p.rcond : kInf;
    const double re = p.value.real();
    p.side = re > p.roundoff_radius    ? PoleSide::kUnstable
             : re < -p.roundoff_radius ? PoleSide::kStable
                                       : PoleSide::kNearAxis;
    p.near_origin = p.side == PoleSide::kNearAxis && std::abs(p.value) <= p.roundoff_radius;
  }
  return out;
}

PoleClassification ClassifyPoles(const Eigen::MatrixXd& a) {
  const EigenvalueConditions c = ComputeEigenvalueConditions(a);
  return ClassifyPoles(c.values, c.rcond, c.balanced_norm_1);
}

PoleClassification ClassifyPoles(const EigenDecomposition& eig) {
  if (eig.value_rcond.size() != eig.values.size()) {
    throw std::invalid_argument(
        "ClassifyPoles: the eigendecomposition carries no eigenvalue conditions (" +
        std::to_string(eig.value_rcond.size()) + " for " + std::to_string(eig.values.size()) +
        " eigenvalues)");
  }
  return ClassifyPoles(eig.values, eig.value_rcond, eig.balanced_norm_1);
}

}  // namespace lvlin
