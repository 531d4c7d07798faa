#pragma once
// Time-varying bending modes: modal data given at a few flight times,
// interpolated in flight time with mode identity kept by the modal assurance
// criterion (MAC), not by list position.
//
// Between two flight conditions the modes of a plane are matched by their
// shapes. For mode shapes a and b (vectors of displacement and slope at every
// station, slopes multiplied by `slope_length_m` so both parts are lengths)
//
//     MAC(a, b) = (a^T b)^2 / ((a^T a)(b^T b))      in [0, 1],
//
// 1 for the same shape up to scale and sign, 0 for orthogonal shapes. The
// one-to-one matching that maximises the summed MAC over the plane's modes is
// found by the Hungarian (Kuhn-Munkres) algorithm; a greedy best-first match
// can pair wrongly when shapes change between conditions. A mode's shape at
// the later condition is multiplied by the sign of a^T b (sign alignment), so
// interpolated shapes never pass through zero because a solver flipped an
// eigenvector.
//
// Each physical mode becomes a ModeTrack, named after the first condition.
// When the matching is not the list order (a mode-order swap, typically two
// modes whose frequencies cross), the interpolator reports it; matches with a
// MAC below `min_mac` are reported as uncertain. Within an interval, the
// frequency, damping ratio and the sign-aligned shapes are interpolated
// linearly in flight time; outside the data they are held (clamped). The
// interpolated shapes are mass-normalised up to the interpolation error.
//
// Units: SI (flight time s, omega rad/s), as in lib/modal_data.h.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "lib/modal_data.h"

namespace lvlin {

struct MacOptions {
  /// Length multiplying the slopes in the MAC vector [disp; slope_length_m * slope],
  /// so slope and displacement weigh alike; 1 m suits a launcher of tens of
  /// metres whose slopes per unit displacement are of order 0.1 1/m.
  double slope_length_m = 1.0;
  /// Matches with a lower MAC are reported as uncertain (and kept). 0.6 is
  /// below the 0.8-0.9 usually taken as "same shape", so it flags real doubt.
  double min_mac = 0.6;
  /// "" or the first bad field (lib/option_check.h): slope_length_m >= 0
  /// (0 compares displacements alone), min_mac in [0, 1].
  std::string Validate() const;
};

/// MAC of two shape vectors of equal size; 0 if either is zero.
double ModalAssuranceCriterion(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

/// The MAC vector of a mode: [displacement; slope_length_m * slope]. The
/// three functions taking MacOptions throw std::invalid_argument
/// "<function>: <Validate()>" for bad options.
Eigen::VectorXd MacShapeVector(const BendingMode& mode, const MacOptions& options = {});

/// MAC between the modes of `plane` in two conditions, [n_a x n_b], in the
/// conditions' list order within the plane.
Eigen::MatrixXd MacMatrix(const ModalCondition& a, const ModalCondition& b, BendingPlane plane,
                          const MacOptions& options = {});

/// Hungarian (Kuhn-Munkres) assignment on a square matrix: column assigned to
/// each row so that the sum of the chosen entries is largest. O(n^3).
std::vector<int> MaxSumAssignment(const Eigen::MatrixXd& score);

/// One physical mode followed through the flight conditions.
struct ModeTrack {
  std::string name;              ///< name at the first condition
  BendingPlane plane = BendingPlane::kPitch;
  std::vector<int> mode_index;   ///< [num conditions] index into conditions[k].modes
  std::vector<double> sign;      ///< [num conditions] +1/-1 aligning the shape with condition 0
  std::vector<double> mac;       ///< [num conditions] MAC with the previous match (1 at k = 0)
};

class ModalInterpolator {
 public:
  /// Validates the data (ValidateModalData, InputError naming `source`) and
  /// tracks the modes by MAC.
  explicit ModalInterpolator(ModalData data, MacOptions options = {}, const std::string& source = "modes");

  const ModalData& data() const { return data_; }
  /// One track per mode of the first condition, in its list order.
  const std::vector<ModeTrack>& tracks() const { return tracks_; }
  /// Human-readable findings: mode-order swaps and uncertain matches, e.g.
  /// "t = 50 s -> 100 s, pitch plane: mode order changed; matched by MAC:
  ///  'pitch1' continues as 'pitch2' (MAC 0.998), 'pitch2' as 'pitch1' (MAC 0.999)".
  const std::vector<std::string>& report() const { return report_; }

  /// The modes at a flight time: one per track, named after the track,
  /// shapes sign-aligned with the first condition, linear in time between
  /// conditions and held outside them. `source` says which conditions.
  ModalCondition At(double flight_time_s) const;
  /// The same into `out`, reusing its storage (no allocation when `out`
  /// already holds this interpolator's modes).
  void At(double flight_time_s, ModalCondition& out) const;

 private:
  ModalData data_;
  MacOptions options_;
  std::vector<ModeTrack> tracks_;
  std::vector<std::string> report_;
};

}  // namespace lvlin
