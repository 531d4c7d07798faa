#include "linearize/ridders.h"

#include <limits>
#include <stdexcept>
#include <vector>

#include "lib/option_check.h"

namespace lvlin {

std::string RiddersOptions::Validate() const {
  return OptionCheck()
      .Exceeds("con", con, 1)
      .AtLeast("table_size", table_size, 2)
      .Exceeds("safe", safe, 1)
      .message();
}

RiddersResult RiddersDerivative(const std::function<Eigen::VectorXd(double)>& g, double h0,
                                const RiddersOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("RiddersDerivative: " + problem);
  if (!(h0 > 0.0)) throw std::invalid_argument("RiddersDerivative: h0 must be positive");
  const int ntab = options.table_size;
  const double con2 = options.con * options.con;
  RiddersResult out;
  auto central = [&](double h) -> Eigen::VectorXd {
    Eigen::VectorXd gp = g(h);
    Eigen::VectorXd gm = g(-h);
    out.evaluations += 2;
    if (gp.size() != gm.size()) throw std::invalid_argument("RiddersDerivative: size of g changed");
    return (gp - gm) / (2.0 * h);
  };
  // a[i][j]: row i = order of extrapolation, column j = step index.
  std::vector<std::vector<Eigen::VectorXd>> a(ntab, std::vector<Eigen::VectorXd>(ntab));
  double h = h0;
  a[0][0] = central(h);
  const Eigen::Index k = a[0][0].size();
  out.derivative = a[0][0];
  out.error = Eigen::VectorXd::Constant(k, std::numeric_limits<double>::max());
  std::vector<char> done(k, 0);
  for (int j = 1; j < ntab; ++j) {
    h /= options.con;
    a[0][j] = central(h);
    if (a[0][j].size() != k) throw std::invalid_argument("RiddersDerivative: size of g changed");
    double fac = con2;
    for (int i = 1; i <= j; ++i) {
      a[i][j] = (a[i - 1][j] * fac - a[i - 1][j - 1]) / (fac - 1.0);
      fac *= con2;
      for (Eigen::Index c = 0; c < k; ++c) {
        if (done[c]) continue;
        const double errt = std::max(std::abs(a[i][j][c] - a[i - 1][j][c]),
                                     std::abs(a[i][j][c] - a[i - 1][j - 1][c]));
        if (errt <= out.error[c]) {
          out.error[c] = errt;
          out.derivative[c] = a[i][j][c];
        }
      }
    }
    bool all_done = true;
    for (Eigen::Index c = 0; c < k; ++c) {
      if (!done[c] && std::abs(a[j][j][c] - a[j - 1][j - 1][c]) >= options.safe * out.error[c])
        done[c] = 1;
      all_done = all_done && done[c];
    }
    if (all_done) break;
  }
  return out;
}

}  // namespace lvlin
