#pragma once
// Eigen table of a LinearModel: the modes of A with their frequency, damping,
// time constant, stability and the states that take part in each.
//
// For each eigenvalue lambda of A (n x n; LAPACK dgeev through
// analysis/eigen_decomposition.h), with right eigenvector v (A v = lambda v)
// and left eigenvector w (w^T A = lambda w^T, scaled so w^T v = 1, i.e. the
// rows of V^{-1}, from LAPACK's left eigenvectors without an inverse):
//
//   freq_hz          = |lambda| / (2 pi)       natural (undamped) frequency, for
//                                              complex AND real eigenvalues (a real
//                                              pole's corner frequency); 0 for lambda = 0
//   damping          = -Re(lambda) / |lambda|  1 for a stable real pole, -1 for an
//                                              unstable one, 0 on the imaginary axis
//                                              (including lambda = 0)
//   time_constant_s  = 1 / |Re(lambda)|        for a real pole its time constant
//                                              (e-folding time if unstable); for a
//                                              complex pair the envelope's; +inf on the axis
//   side             stable / unstable / within round-off of the imaginary axis, by
//                    the one pole classification (analysis/pole_classification.h):
//                    |Re(lambda)| against the eigenvalue's round-off radius
//                    100 eps ||B||_1 / s_i in the balanced matrix B; a pole that
//                    rounding may put on either side of the axis is neither stable
//                    nor counted unstable
//   stable           = side is stable
//   participation_k  = |v_k w_k| / sum_j |v_j w_j|   (Perez-Arriaga, Verghese and
//                                              Schweppe 1982): the share of state k in the
//                                              mode, independent of the states' units.
//
// Both members of a complex-conjugate pair are listed (positive imaginary
// part first) and point at each other through `conjugate_index`. The table is
// sorted by freq_hz, then by imaginary part (descending), then real part.
//
// A defective A (e.g. a double integrator [0 1; 0 0]) has no basis of
// eigenvectors: V^{-1} does not exist. When V is numerically singular
// (reciprocal 1-norm condition <= 1e-10, EigenDecomposition::defective()) the
// participation falls back to |v_k|^2 /
// ||v||^2 of the unit-norm right eigenvector and `participation_from_right_only`
// is set.

#include <complex>
#include <string>
#include <vector>

#include "analysis/eigen_decomposition.h"
#include "analysis/pole_classification.h"
#include "lib/linear_model.h"

namespace lvlin {

struct EigenEntry {
  std::complex<double> value;     ///< lambda, 1/s
  double freq_hz = 0.0;           ///< |lambda| / 2 pi
  double damping = 0.0;           ///< -Re(lambda) / |lambda|
  double time_constant_s = 0.0;   ///< 1 / |Re(lambda)|, +inf on the imaginary axis
  PoleSide side = PoleSide::kNearAxis;  ///< analysis/pole_classification.h
  bool stable = false;            ///< side == PoleSide::kStable
  double roundoff_radius = 0.0;   ///< the classification's r_i, 1/s
  std::vector<std::string> dominant;        ///< state names, largest participation first
  std::vector<double> dominant_participation;  ///< their participation factors (sum over all states = 1)
  int conjugate_index = -1;       ///< index of the conjugate partner in the table, -1 if real
  bool participation_from_right_only = false;  ///< defective A: see above
};

/// The eigen table of model.A, sorted by frequency. `num_dominant` states are
/// listed per mode (fewer if the model has fewer states; states with a
/// participation below 1% are left out, but the largest is always listed).
/// Names come from model.state_names ("x1", "x2", ... where missing).
/// Throws std::invalid_argument if A is not square or holds NaN/Inf.
std::vector<EigenEntry> ComputeEigenTable(const LinearModel& model, int num_dominant = 3);

/// The same from an eigendecomposition of model.A computed once and shared
/// (with the margins and the CSI check). Throws std::invalid_argument if
/// `eig` is not of model.A (CheckEigenDecompositionOf) or was not made by
/// ComputeEigenDecomposition (no eigenvalue conditions).
std::vector<EigenEntry> ComputeEigenTable(const LinearModel& model, const EigenDecomposition& eig,
                                          int num_dominant = 3);

}  // namespace lvlin
