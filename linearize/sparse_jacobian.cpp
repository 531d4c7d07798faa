#include "linearize/sparse_jacobian.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "lib/option_check.h"
#include "lib/parallel_for.h"

namespace lvlin {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// [xdot; y] at Retract(x0, dx) with input deltas du.
Eigen::VectorXd Stacked(const TangentSpaceModel& model, const Eigen::VectorXd& dx,
                        const Eigen::VectorXd& du, Eigen::VectorXd* state = nullptr) {
  Eigen::VectorXd xdot, y;
  model.EvaluateAmbient(dx, du, &xdot, &y, state);
  Eigen::VectorXd out(xdot.size() + y.size());
  out << xdot, y;
  return out;
}

// std::invalid_argument "<entry>: threads must be >= 0, got -1" below 0.
void CheckThreads(int threads, const char* entry) {
  if (const std::string problem = OptionCheck().AtLeast("threads", threads, 0).message(); !problem.empty())
    throw std::invalid_argument(std::string(entry) + ": " + problem);
}

}  // namespace

long JacobianPattern::nonzeros() const {
  long k = 0;
  for (const auto& c : column_rows) k += static_cast<long>(c.size());
  return k;
}

Eigen::MatrixXi JacobianPattern::Dense() const {
  Eigen::MatrixXi d = Eigen::MatrixXi::Zero(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r : column_rows[c]) d(r, c) = 1;
  return d;
}

ColumnColouring CurtisPowellReidColouring(const JacobianPattern& pattern,
                                          const std::vector<int>& singleton_columns) {
  const int nc = pattern.cols;
  if (static_cast<int>(pattern.column_rows.size()) != nc)
    throw std::invalid_argument("CurtisPowellReidColouring: pattern has " +
                                std::to_string(pattern.column_rows.size()) + " column lists for " +
                                std::to_string(nc) + " columns");
  std::vector<std::vector<int>> row_cols(pattern.rows);
  for (int c = 0; c < nc; ++c)
    for (int r : pattern.column_rows[c]) {
      if (r < 0 || r >= pattern.rows)
        throw std::invalid_argument("CurtisPowellReidColouring: row index out of range");
      row_cols[r].push_back(c);
    }
  std::vector<char> single(nc, 0);
  for (int c : singleton_columns) {
    if (c < 0 || c >= nc)
      throw std::invalid_argument("CurtisPowellReidColouring: singleton column out of range: " +
                                  std::to_string(c));
    single[c] = 1;
  }
  ColumnColouring out;
  out.colour_of_column.assign(nc, -1);
  std::vector<int> order(nc);
  for (int c = 0; c < nc; ++c) order[c] = c;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return pattern.column_rows[a].size() > pattern.column_rows[b].size();
  });
  std::vector<int> mark;  // mark[colour] == c: colour forbidden for column c
  std::vector<char> singleton_colour;
  for (int c : order) {
    int colour = -1;
    if (!single[c]) {
      for (int r : pattern.column_rows[c])
        for (int other : row_cols[r]) {
          const int k = out.colour_of_column[other];
          if (k >= 0) mark[k] = c;
        }
      for (int k = 0; k < out.num_colours(); ++k)
        if (mark[k] != c && !singleton_colour[k]) {
          colour = k;
          break;
        }
    }
    if (colour < 0) {
      colour = out.num_colours();
      out.columns_of_colour.emplace_back();
      mark.push_back(-1);
      singleton_colour.push_back(single[c]);
    }
    out.colour_of_column[c] = colour;
    out.columns_of_colour[colour].push_back(c);
  }
  for (auto& cols : out.columns_of_colour) std::sort(cols.begin(), cols.end());
  return out;
}

std::vector<int> ManifoldColumns(const TangentSpaceModel& model) {
  std::vector<int> m;
  for (int i = 0; i < model.num_tangent(); ++i)
    if (model.vector_state_of_tangent()[i] < 0) m.push_back(i);
  return m;
}

std::string PatternProbeOptions::Validate() const {
  return OptionCheck()
      .AtLeast("random_points", random_points, 0)
      .Require(include_point || random_points >= 1,
               [] { return std::string("no probe point: include_point is false and random_points is 0"); })
      .Positive("random_radius", random_radius)
      .InOpenClosed("probe_relative_step", probe_relative_step, 0, 1)
      .message();
}

JacobianPattern ProbeJacobianPattern(const TangentSpaceModel& model,
                                     const PatternProbeOptions& options, long* evaluations, int threads) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument("ProbeJacobianPattern: " + problem);
  CheckThreads(threads, "ProbeJacobianPattern");
  long used = 0;
  const int nt = model.num_tangent(), m = model.num_inputs();
  JacobianPattern p;
  p.rows = model.system().num_states() + model.num_outputs();
  p.cols = nt + m;
  std::vector<std::vector<char>> nz(p.cols, std::vector<char>(p.rows, 0));
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int point = options.include_point ? 0 : 1; point <= options.random_points; ++point) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(nt), du = Eigen::VectorXd::Zero(m);
    if (point > 0) {
      for (int i = 0; i < nt; ++i) dx[i] = options.random_radius * u(rng) * model.tangent_scale()[i];
      for (int k = 0; k < m; ++k) du[k] = options.random_radius * u(rng) * model.input_scale()[k];
    }
    const Eigen::VectorXd base = Stacked(model, dx, du);
    // Each column marks its own entries of nz.
    ParallelFor(static_cast<std::size_t>(p.cols), threads, [&](std::size_t column) {
      const int c = static_cast<int>(column);
      Eigen::VectorXd dxc = dx, duc = du;
      if (c < nt) {
        dxc[c] += options.probe_relative_step * model.tangent_scale()[c];
      } else {
        duc[c - nt] += options.probe_relative_step * model.input_scale()[c - nt];
      }
      const Eigen::VectorXd f = Stacked(model, dxc, duc);
      for (int r = 0; r < p.rows; ++r)
        if (f[r] != base[r] || std::isnan(f[r]) != std::isnan(base[r])) nz[column][r] = 1;
    });
    used += 1 + p.cols;
  }
  p.column_rows.resize(p.cols);
  for (int c = 0; c < p.cols; ++c)
    for (int r = 0; r < p.rows; ++r)
      if (nz[c][r]) p.column_rows[c].push_back(r);
  if (evaluations) *evaluations = used;
  return p;
}

SparseJacobianResult ColouredCentralDifferenceJacobians(const TangentSpaceModel& model,
                                                        const JacobianPattern& pattern, int threads) {
  return ColouredCentralDifferenceJacobians(
      model, pattern, CurtisPowellReidColouring(pattern, ManifoldColumns(model)), threads);
}

SparseJacobianResult ColouredCentralDifferenceJacobians(const TangentSpaceModel& model,
                                                        const JacobianPattern& pattern,
                                                        const ColumnColouring& colouring, int threads) {
  CheckThreads(threads, "ColouredCentralDifferenceJacobians");
  const int nt = model.num_tangent(), m = model.num_inputs(), p = model.num_outputs();
  const int ns = model.system().num_states();
  if (pattern.rows != ns + p || pattern.cols != nt + m ||
      static_cast<int>(pattern.column_rows.size()) != pattern.cols ||
      static_cast<int>(colouring.colour_of_column.size()) != pattern.cols) {
    throw std::invalid_argument(
        "ColouredCentralDifferenceJacobians: pattern is " + std::to_string(pattern.rows) + " x " +
        std::to_string(pattern.cols) + ", the model needs " + std::to_string(ns + p) + " x " +
        std::to_string(nt + m) + " (states + outputs by tangent + inputs)");
  }
  SparseJacobianResult res;
  res.num_colours = colouring.num_colours();
  res.dense_evaluations = 2L * (nt + m);
  const std::vector<int>& vec = model.vector_state_of_tangent();
  const std::size_t colours = colouring.columns_of_colour.size();

  // The evaluations, each into its own slot: 2 g and 2 g + 1 the plus and
  // minus perturbations of colour g's columns together, the last two the
  // safety check's along a random combination d of every column.
  const Eigen::VectorXd zero_x = Eigen::VectorXd::Zero(nt), zero_u = Eigen::VectorXd::Zero(m);
  const std::size_t slots = 2 * colours + 2;
  std::vector<Eigen::VectorXd> slot_dx(slots, zero_x), slot_du(slots, zero_u);
  std::vector<std::vector<double>> hsum(colours);  // per colour and column: hp + hm
  for (std::size_t g = 0; g < colours; ++g) {
    const std::vector<int>& cols = colouring.columns_of_colour[g];
    hsum[g].resize(cols.size());
    for (size_t q = 0; q < cols.size(); ++q) {
      const int c = cols[q];
      double hp, hm;
      if (c < nt) {
        hp = hm = model.tangent_steps()[c];
        if (vec[c] >= 0) RepresentableSteps(model.x0()[vec[c]], hp, &hp, &hm);
        slot_dx[2 * g][c] = hp;
        slot_dx[2 * g + 1][c] = -hm;
      } else {
        RepresentableSteps(model.u0()[c - nt], model.input_steps()[c - nt], &hp, &hm);
        slot_du[2 * g][c - nt] = hp;
        slot_du[2 * g + 1][c - nt] = -hm;
      }
      hsum[g][q] = hp + hm;
    }
  }
  Eigen::VectorXd d(nt + m);
  {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(0.5, 1.0);
    std::bernoulli_distribution sign(0.5);
    for (int c = 0; c < nt + m; ++c) {
      const double h = c < nt ? model.tangent_steps()[c] : model.input_steps()[c - nt];
      d[c] = (sign(rng) ? 1.0 : -1.0) * u(rng) * h;
    }
  }
  slot_dx[slots - 2] = d.head(nt);
  slot_du[slots - 2] = d.tail(m);
  slot_dx[slots - 1] = -d.head(nt);
  slot_du[slots - 1] = -d.tail(m);
  std::vector<Eigen::VectorXd> slot_f(slots), slot_x(slots);
  ParallelFor(slots, threads, [&](std::size_t k) {
    slot_f[k] = Stacked(model, slot_dx[k], slot_du[k], k < 2 * colours ? &slot_x[k] : nullptr);
  });

  // Ambient Jacobian [dxdot; dy] / [d(dx), d(du)], dense storage.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(ns + p, nt + m);
  for (std::size_t g = 0; g < colours; ++g) {
    const std::vector<int>& cols = colouring.columns_of_colour[g];
    const Eigen::VectorXd &fp = slot_f[2 * g], &fm = slot_f[2 * g + 1];
    const Eigen::VectorXd &xp = slot_x[2 * g], &xm = slot_x[2 * g + 1];
    for (size_t q = 0; q < cols.size(); ++q) {
      const int c = cols[q];
      const double step = c < nt && vec[c] >= 0 ? xp[vec[c]] - xm[vec[c]] : hsum[g][q];
      for (int r : pattern.column_rows[c]) J(r, c) = (fp[r] - fm[r]) / step;
    }
  }
  res.evaluations = static_cast<long>(slots);

  // The safety check: the measured difference along d against J d.
  {
    const Eigen::VectorXd& fp = slot_f[slots - 2];
    const Eigen::VectorXd& fm = slot_f[slots - 1];
    const Eigen::VectorXd measured = 0.5 * (fp - fm);
    const Eigen::VectorXd predicted = J * d;
    const Eigen::VectorXd size = J.cwiseAbs() * d.cwiseAbs();
    // Natural size of each row, for a floor below which a change is
    // rounding in the model, not a missed dependence: the tangent scale of
    // the state (per second), the smallest manifold scale for manifold state
    // components, max(|y0|, 1e-2) for outputs.
    Eigen::VectorXd row_scale = Eigen::VectorXd::Constant(ns + p, -1.0);
    double manifold_scale = std::numeric_limits<double>::infinity();
    for (int i = 0; i < nt; ++i) {
      if (vec[i] >= 0) {
        row_scale[vec[i]] = model.tangent_scale()[i];
      } else {
        manifold_scale = std::min(manifold_scale, model.tangent_scale()[i]);
      }
    }
    if (!std::isfinite(manifold_scale)) manifold_scale = 1.0;
    for (int r = 0; r < ns; ++r)
      if (row_scale[r] < 0) row_scale[r] = manifold_scale;
    for (int k = 0; k < p; ++k) row_scale[ns + k] = std::max(std::abs(model.y0()[k]), 1e-2);
    const double rel_step = model.tangent_steps().size() > 0
                                ? (model.tangent_steps().cwiseQuotient(model.tangent_scale())).minCoeff()
                                : 1e-6;
    double worst = 0.0;
    for (int r = 0; r < ns + p; ++r) {
      const double tol = 1e-6 * size[r] + 1e3 * kEps * (std::abs(fp[r]) + std::abs(fm[r])) +
                         1e-9 * rel_step * row_scale[r];
      worst = std::max(worst, std::abs(measured[r] - predicted[r]) / tol);
    }
    res.safety_check_ratio = worst;
    res.safety_check_passed = worst <= 1.0;
  }

  if (res.safety_check_passed) {
    TangentJacobians& T = res.jacobians;
    T.A = model.chart_derivative() * J.topLeftCorner(ns, nt) + model.chart_rate_term();
    T.B = model.chart_derivative() * J.topRightCorner(ns, m);
    T.C = J.bottomLeftCorner(p, nt);
    T.D = J.bottomRightCorner(p, m);
    T.evaluations = res.evaluations;
    res.note = "coloured central differences (Curtis-Powell-Reid), " +
               std::to_string(res.num_colours) + " colours, " + std::to_string(res.evaluations) +
               " model evaluations (dense: " + std::to_string(res.dense_evaluations) + ")";
  } else {
    res.fell_back_to_dense = true;
    res.jacobians = CentralDifferenceJacobians(model, threads);
    res.evaluations += res.jacobians.evaluations;
    res.jacobians.evaluations = res.evaluations;
    res.note = "coloured central differences failed their safety check (a nonzero outside the "
               "pattern, residual " + std::to_string(res.safety_check_ratio) +
               " x tolerance); dense central differences used, " + std::to_string(res.evaluations) +
               " model evaluations";
  }
  return res;
}

}  // namespace lvlin
