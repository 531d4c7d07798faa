#include "linearize/numerical_jacobian.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "lib/option_check.h"
#include "lib/parallel_for.h"

namespace lvlin {
namespace {

// A System scale (tangent_scale, step_scale): one positive, finite entry per
// tangent coordinate, else std::logic_error naming the method.
void RequireScale(const System& system, const Eigen::VectorXd& scale, const char* method) {
  if (scale.size() != system.num_tangent())
    throw std::logic_error(std::string("System::") + method + " has the wrong size");
  for (Eigen::Index i = 0; i < scale.size(); ++i)
    if (!(scale[i] > 0.0) || !std::isfinite(scale[i]))
      throw std::logic_error(std::string("System::") + method + " must be positive and finite (coordinate " +
                             system.tangent_specs().at(static_cast<std::size_t>(i)).name + ")");
}

// A Jacobian function's thread count (lib/parallel_for.h), or
// std::invalid_argument "<entry>: threads must be >= 0, got -1".
void CheckThreads(int threads, const char* entry) {
  if (const std::string problem = OptionCheck().AtLeast("threads", threads, 0).message(); !problem.empty())
    throw std::invalid_argument(std::string(entry) + ": " + problem);
}

// The options, or std::invalid_argument "<entry>: <Validate()>".
const NumericalJacobianOptions& ValidOptions(const NumericalJacobianOptions& options, const char* entry) {
  if (const std::string problem = options.Validate(); !problem.empty())
    throw std::invalid_argument(std::string(entry) + ": " + problem);
  return options;
}

}  // namespace

std::string NumericalJacobianOptions::Validate() const {
  OptionCheck check;
  check.InClosed("relative_step", relative_step, 1.4901161193847656e-08, 1);  // sqrt(DBL_EPSILON)
  // (Entries, not structured bindings: clang 14 cannot capture a binding.)
  for (const auto& entry : scale_by_unit)
    check.Require(std::isfinite(entry.second) && entry.second > 0, [&] {
      return "scale_by_unit[" + entry.first + "] must be positive, got " + FormatNumber(entry.second);
    });
  check.Positive("default_signal_scale", default_signal_scale);
  for (const auto& entry : scale_by_signal)
    check.Require(std::isfinite(entry.second) && entry.second > 0, [&] {
      return "scale_by_signal[" + entry.first + "] must be positive, got " + FormatNumber(entry.second);
    });
  return check.Nested("ridders", ridders.Validate()).Positive("ridders_initial_step", ridders_initial_step).message();
}

std::vector<int> AllColumns(int n) {
  std::vector<int> c(n);
  for (int i = 0; i < n; ++i) c[i] = i;
  return c;
}

void RepresentableSteps(double v, double h, double* hp, double* hm) {
  volatile double up = v + h;
  volatile double down = v - h;
  *hp = up - v;
  *hm = v - down;
  if (!(*hp > 0.0)) *hp = h;
  if (!(*hm > 0.0)) *hm = h;
}

// The constructor runs the named steps below in order: the ids and the
// injection checked, the one evaluation at the point (openings frozen there),
// the tangent scale, the chart's vector coordinates, its derivative M(x0) and
// rate term, and the central-difference steps.
TangentSpaceModel::TangentSpaceModel(const System& system, const OperatingPoint& point,
                                     std::vector<int> input_ids, std::vector<int> output_ids,
                                     const std::vector<int>& opening_ids,
                                     const NumericalJacobianOptions& options)
    : system_(system),
      t_(point.t),
      options_(ValidOptions(options, "TangentSpaceModel")),
      x0_(point.x),
      input_ids_(std::move(input_ids)),
      output_ids_(std::move(output_ids)) {
  CheckStateAndIds(opening_ids);
  SetInjection(point.injection);
  EvaluateAtPoint(opening_ids);
  scale_ = system_.tangent_scale(x0_);
  RequireScale(system_, scale_, "tangent_scale");
  FindVectorCoordinates();
  ComputeChartDerivative();
  ComputeChartRateTerm();
  ComputeTangentSteps();
  ComputeInputScalesAndSteps();
}

// --- The state's size, every id in the registry, no input twice ---
void TangentSpaceModel::CheckStateAndIds(const std::vector<int>& opening_ids) const {
  const SignalRegistry& reg = system_.signals();
  const int ns = system_.num_states();
  if (x0_.size() != ns)
    throw std::invalid_argument("TangentSpaceModel: state has size " + std::to_string(x0_.size()) +
                                ", the system has " + std::to_string(ns) + " states");
  auto check_ids = [&](const std::vector<int>& ids, const char* what) {
    for (int id : ids)
      if (id < 0 || id >= reg.size())
        throw std::invalid_argument(std::string("TangentSpaceModel: ") + what +
                                    " signal id out of range: " + std::to_string(id));
  };
  check_ids(input_ids_, "input");
  check_ids(output_ids_, "output");
  check_ids(opening_ids, "opening");
  for (size_t a = 0; a < input_ids_.size(); ++a)
    for (size_t b = a + 1; b < input_ids_.size(); ++b)
      if (input_ids_[a] == input_ids_[b])
        throw std::invalid_argument("TangentSpaceModel: input signal listed twice: " +
                                    reg.spec(input_ids_[a]).name);
}

// --- The point's injection (none: nothing injected), sized to the registry ---
void TangentSpaceModel::SetInjection(const SignalInjection& point_injection) {
  const SignalRegistry& reg = system_.signals();
  if (point_injection.empty()) {
    injection_ = SignalInjection::None(reg);
  } else {
    injection_ = point_injection;
    if (static_cast<int>(injection_.opened.size()) != reg.size() ||
        injection_.opened_value.size() != reg.size() || injection_.delta.size() != reg.size())
      throw std::invalid_argument("TangentSpaceModel: injection not sized to the signal registry");
  }
}

// --- The point itself: one evaluation; xdot0, the openings, u0, y0 ---
void TangentSpaceModel::EvaluateAtPoint(const std::vector<int>& opening_ids) {
  const SignalRegistry& reg = system_.signals();
  // Openings freeze the used value there, so this evaluation is also the
  // opened system's value at the point.
  xdot0_.resize(system_.num_states());
  SignalValues values;
  values.Reset(reg, &injection_);
  system_.Evaluate(t_, x0_, &injection_, &values, &xdot0_);
  evaluations_.Add();
  for (int id : opening_ids) {
    if (injection_.opened[id]) continue;
    injection_.opened[id] = 1;
    injection_.opened_value[id] = values.used(id) - injection_.delta[id];
  }
  u0_.resize(num_inputs());
  for (int k = 0; k < num_inputs(); ++k) u0_[k] = values.used(input_ids_[k]);
  y0_.resize(num_outputs());
  for (int k = 0; k < num_outputs(); ++k) y0_[k] = values.computed(output_ids_[k]);
}

// --- Vector-space coordinates (header, "The tangent-space dynamics") ---
// Chart derivative by central differences of Local at x0: finds the
// vector-space coordinates (unit rows) and checks the block structure.
void TangentSpaceModel::FindVectorCoordinates() {
  const int ns = system_.num_states(), nt = system_.num_tangent();
  Eigen::MatrixXd m_fd(nt, ns);
  for (int j = 0; j < ns; ++j) {
    const double s = 1e-4 * std::max(1.0, std::abs(x0_[j]));
    Eigen::VectorXd xp = x0_, xm = x0_;
    xp[j] += s;
    xm[j] -= s;
    m_fd.col(j) = (system_.Local(x0_, xp) - system_.Local(x0_, xm)) / (xp[j] - xm[j]);
  }
  vector_state_.assign(nt, -1);
  std::vector<int> claimed(ns, -1);
  for (int i = 0; i < nt; ++i) {
    Eigen::Index j;
    const double big = m_fd.row(i).cwiseAbs().maxCoeff(&j);
    if (std::abs(big - 1.0) > 1e-8) continue;
    Eigen::RowVectorXd rest = m_fd.row(i);
    rest[j] = 0.0;
    if (rest.cwiseAbs().maxCoeff() > 1e-8 || m_fd(i, j) < 0.0) continue;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nt);
    e[i] = scale_[i];
    Eigen::VectorXd moved = system_.Retract(x0_, e) - x0_;
    moved[j] -= scale_[i];
    if (moved.cwiseAbs().maxCoeff() > 1e-12 * std::max(std::abs(x0_[j]), scale_[i])) continue;
    if (claimed[j] >= 0) {
      vector_state_[claimed[j]] = -1;
      continue;
    }
    claimed[j] = i;
    vector_state_[i] = static_cast<int>(j);
  }
  for (int i = 0; i < nt; ++i)
    if (vector_state_[i] < 0) manifold_rows_.push_back(i);
  for (int j = 0; j < ns; ++j)
    if (claimed[j] < 0 || vector_state_[claimed[j]] != j) manifold_cols_.push_back(j);
  for (int i : manifold_rows_)
    for (int j = 0; j < ns; ++j)
      if (claimed[j] >= 0 && vector_state_[claimed[j]] == j && std::abs(m_fd(i, j)) > 1e-8)
        throw std::logic_error("System::Local: manifold coordinate " +
                               system_.tangent_specs().at(i).name +
                               " depends on a vector-space state component");
}

// --- M(x0): unit rows for vector coordinates, Ridders on the manifold
// block; and the affine offset f0 = M(x0) xdot0 ---
void TangentSpaceModel::ComputeChartDerivative() {
  const int ns = system_.num_states(), nt = system_.num_tangent();
  m0_ = Eigen::MatrixXd::Zero(nt, ns);
  for (int i = 0; i < nt; ++i)
    if (vector_state_[i] >= 0) m0_(i, vector_state_[i]) = 1.0;
  if (!manifold_rows_.empty()) {
    for (int j : manifold_cols_) {
      auto g = [&](double s) {
        Eigen::VectorXd x = x0_;
        x[j] += s;
        const Eigen::VectorXd l = system_.Local(x0_, x);
        Eigen::VectorXd out(manifold_rows_.size());
        for (size_t r = 0; r < manifold_rows_.size(); ++r) out[r] = l[manifold_rows_[r]];
        return out;
      };
      const RiddersResult d = RiddersDerivative(g, options_.ridders_initial_step, options_.ridders);
      for (size_t r = 0; r < manifold_rows_.size(); ++r) m0_(manifold_rows_[r], j) = d.derivative[r];
    }
  }
  f0_ = m0_ * xdot0_;
}

// --- Chart term [dM(Retract(x0, dx))/d(dx_i)] * xdot0: only manifold rows
// and columns, only when xdot0 has a manifold component ---
void TangentSpaceModel::ComputeChartRateTerm() {
  const int ns = system_.num_states(), nt = system_.num_tangent();
  chart_term_ = Eigen::MatrixXd::Zero(nt, nt);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(ns);
  for (int j : manifold_cols_) v[j] = xdot0_[j];
  if (manifold_rows_.empty() || !(v.cwiseAbs().maxCoeff() > 0.0)) return;
  for (int i : manifold_rows_) {
    auto g = [&](double tau) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(nt);
      e[i] = tau;
      const Eigen::VectorXd md = ChartDirectional(system_.Retract(x0_, e), v);
      Eigen::VectorXd out(manifold_rows_.size());
      for (size_t r = 0; r < manifold_rows_.size(); ++r) out[r] = md[manifold_rows_[r]];
      return out;
    };
    const RiddersResult d = RiddersDerivative(g, options_.ridders_initial_step * scale_[i], options_.ridders);
    for (size_t r = 0; r < manifold_rows_.size(); ++r) chart_term_(manifold_rows_[r], i) = d.derivative[r];
  }
}

// --- h_i = relative_step * max(step_scale_i, |x0_j|) (|x0_j| for vector
// coordinates only) ---
void TangentSpaceModel::ComputeTangentSteps() {
  const int nt = system_.num_tangent();
  const Eigen::VectorXd step_scale = system_.step_scale(t_, x0_);
  RequireScale(system_, step_scale, "step_scale");
  tangent_steps_.resize(nt);
  for (int i = 0; i < nt; ++i) {
    const double size = vector_state_[i] >= 0 ? std::max(step_scale[i], std::abs(x0_[vector_state_[i]]))
                                              : step_scale[i];
    tangent_steps_[i] = options_.relative_step * size;
  }
}

// --- Each input's scale (by name, else by unit, else the default) and
// its step h_k = relative_step * max(scale_k, |u0_k|) ---
void TangentSpaceModel::ComputeInputScalesAndSteps() {
  const SignalRegistry& reg = system_.signals();
  input_scale_.resize(num_inputs());
  input_steps_.resize(num_inputs());
  for (int k = 0; k < num_inputs(); ++k) {
    const SignalSpec& spec = reg.spec(input_ids_[k]);
    double s = options_.default_signal_scale;
    if (auto it = options_.scale_by_signal.find(spec.name); it != options_.scale_by_signal.end())
      s = it->second;
    else if (auto u = options_.scale_by_unit.find(spec.unit); u != options_.scale_by_unit.end())
      s = u->second;
    input_scale_[k] = s;
    input_steps_[k] = options_.relative_step * std::max(s, std::abs(u0_[k]));
  }
}

Eigen::VectorXd TangentSpaceModel::ChartDirectional(const Eigen::VectorXd& x,
                                                    const Eigen::VectorXd& v) const {
  // M(x) v for a direction v with only manifold components: d/ds Local(x0, x + s v).
  const double vmax = v.cwiseAbs().maxCoeff();
  if (vmax == 0.0) return Eigen::VectorXd::Zero(num_tangent());
  auto g = [&](double s) -> Eigen::VectorXd { return system_.Local(x0_, x + s * v); };
  return RiddersDerivative(g, options_.ridders_initial_step / vmax, options_.ridders).derivative;
}

void TangentSpaceModel::EvaluateAmbient(const Eigen::VectorXd& dx, const Eigen::VectorXd& du,
                                        Eigen::VectorXd* xdot, Eigen::VectorXd* y,
                                        Eigen::VectorXd* state,
                                        Eigen::VectorXd* used_inputs) const {
  // The injection and the signal values are this call's own, so that
  // evaluations may run concurrently (header, "Threads").
  const SignalRegistry& reg = system_.signals();
  SignalInjection inj = injection_;
  for (int k = 0; k < num_inputs(); ++k) inj.delta[input_ids_[k]] += du[k];
  const Eigen::VectorXd x = system_.Retract(x0_, dx);
  xdot->resize(system_.num_states());
  SignalValues values;
  values.Reset(reg, &inj);
  system_.Evaluate(t_, x, &inj, &values, xdot);
  evaluations_.Add();
  if (y) {
    y->resize(num_outputs());
    for (int k = 0; k < num_outputs(); ++k) (*y)[k] = values.computed(output_ids_[k]);
  }
  if (used_inputs) {
    used_inputs->resize(num_inputs());
    for (int k = 0; k < num_inputs(); ++k) (*used_inputs)[k] = values.used(input_ids_[k]);
  }
  if (state) *state = x;
}

void TangentSpaceModel::EvaluateTangent(const Eigen::VectorXd& dx, const Eigen::VectorXd& du,
                                        Eigen::VectorXd* f, Eigen::VectorXd* y) const {
  Eigen::VectorXd xdot, x;
  EvaluateAmbient(dx, du, &xdot, y, &x);
  f->resize(num_tangent());
  for (int i = 0; i < num_tangent(); ++i)
    if (vector_state_[i] >= 0) (*f)[i] = xdot[vector_state_[i]];
  if (!manifold_rows_.empty()) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(xdot.size());
    for (int j : manifold_cols_) v[j] = xdot[j];
    const Eigen::VectorXd md = ChartDirectional(x, v);
    for (int i : manifold_rows_) (*f)[i] = md[i];
  }
}

TangentJacobians CentralDifferenceJacobians(const TangentSpaceModel& model,
                                            const std::vector<int>& state_columns,
                                            const std::vector<int>& input_columns, int threads) {
  const int nt = model.num_tangent(), m = model.num_inputs(), p = model.num_outputs();
  CheckThreads(threads, "CentralDifferenceJacobians");
  for (int i : state_columns)
    if (i < 0 || i >= nt) throw std::invalid_argument("CentralDifferenceJacobians: state column out of range");
  for (int k : input_columns)
    if (k < 0 || k >= m) throw std::invalid_argument("CentralDifferenceJacobians: input column out of range");
  TangentJacobians J;
  J.A.setConstant(nt, state_columns.size(), std::numeric_limits<double>::quiet_NaN());
  J.C.setConstant(p, state_columns.size(), std::numeric_limits<double>::quiet_NaN());
  J.B.setConstant(nt, input_columns.size(), std::numeric_limits<double>::quiet_NaN());
  J.D.setConstant(p, input_columns.size(), std::numeric_limits<double>::quiet_NaN());
  const Eigen::VectorXd zero_u = Eigen::VectorXd::Zero(m);
  const Eigen::VectorXd zero_x = Eigen::VectorXd::Zero(nt);
  // Column c of A and C (c < |state_columns|), else column c - |state_columns|
  // of B and D: two evaluations, written to that column alone.
  auto state_column = [&](std::size_t c) {
    const int i = state_columns[c];
    const int j = model.vector_state_of_tangent()[i];
    double hp = model.tangent_steps()[i], hm = hp;
    if (j >= 0) RepresentableSteps(model.x0()[j], hp, &hp, &hm);
    Eigen::VectorXd fp, fm, yp, ym, xp, xm;
    Eigen::VectorXd dx = zero_x;
    dx[i] = hp;
    model.EvaluateAmbient(dx, zero_u, &fp, &yp, &xp);
    dx[i] = -hm;
    model.EvaluateAmbient(dx, zero_u, &fm, &ym, &xm);
    const double step = j >= 0 ? xp[j] - xm[j] : hp + hm;
    J.A.col(static_cast<Eigen::Index>(c)) =
        model.chart_derivative() * ((fp - fm) / step) + model.chart_rate_term().col(i);
    J.C.col(static_cast<Eigen::Index>(c)) = (yp - ym) / step;
  };
  auto input_column = [&](std::size_t c) {
    const int k = input_columns[c];
    double hp, hm;
    RepresentableSteps(model.u0()[k], model.input_steps()[k], &hp, &hm);
    Eigen::VectorXd fp, fm, yp, ym;
    Eigen::VectorXd du = zero_u;
    du[k] = hp;
    model.EvaluateAmbient(zero_x, du, &fp, &yp);
    du[k] = -hm;
    model.EvaluateAmbient(zero_x, du, &fm, &ym);
    J.B.col(static_cast<Eigen::Index>(c)) = model.chart_derivative() * ((fp - fm) / (hp + hm));
    J.D.col(static_cast<Eigen::Index>(c)) = (yp - ym) / (hp + hm);
  };
  const std::size_t ns = state_columns.size();
  ParallelFor(ns + input_columns.size(), threads, [&](std::size_t c) {
    if (c < ns) {
      state_column(c);
    } else {
      input_column(c - ns);
    }
  });
  J.evaluations = 2L * static_cast<long>(ns + input_columns.size());
  return J;
}

TangentJacobians CentralDifferenceJacobians(const TangentSpaceModel& model, int threads) {
  return CentralDifferenceJacobians(model, AllColumns(model.num_tangent()), AllColumns(model.num_inputs()),
                                    threads);
}

TangentJacobians RiddersJacobians(const TangentSpaceModel& model,
                                  const NumericalJacobianOptions& options, int threads) {
  ValidOptions(options, "RiddersJacobians");
  CheckThreads(threads, "RiddersJacobians");
  const int nt = model.num_tangent(), m = model.num_inputs(), p = model.num_outputs();
  TangentJacobians J;
  J.A.resize(nt, nt);
  J.C.resize(p, nt);
  J.B.resize(nt, m);
  J.D.resize(p, m);
  J.A_error.resize(nt, nt);
  J.C_error.resize(p, nt);
  J.B_error.resize(nt, m);
  J.D_error.resize(p, m);
  auto stacked = [&](const Eigen::VectorXd& dx, const Eigen::VectorXd& du) {
    Eigen::VectorXd f, y;
    model.EvaluateTangent(dx, du, &f, &y);
    Eigen::VectorXd out(nt + p);
    out << f, y;
    return out;
  };
  // Column c of A and C (c < nt), else column c - nt of B and D, each
  // written to its own column; the evaluations Ridders used, per column.
  std::vector<long> used(static_cast<std::size_t>(nt + m), 0);
  ParallelFor(static_cast<std::size_t>(nt + m), threads, [&](std::size_t column) {
    const int c = static_cast<int>(column);
    if (c < nt) {
      const int i = c;
      auto g = [&](double s) {
        Eigen::VectorXd dx = Eigen::VectorXd::Zero(nt);
        dx[i] = s;
        return stacked(dx, Eigen::VectorXd::Zero(m));
      };
      // The tangent scale only, not |x0|: Ridders' first step must stay inside
      // the region where the model is smooth (a 250 m/s speed would give a
      // 25 m/s first step, across the knots of a Mach table).
      const double size = model.tangent_scale()[i];
      const RiddersResult r = RiddersDerivative(g, options.ridders_initial_step * size, options.ridders);
      J.A.col(i) = r.derivative.head(nt);
      J.C.col(i) = r.derivative.tail(p);
      J.A_error.col(i) = r.error.head(nt);
      J.C_error.col(i) = r.error.tail(p);
      used[column] = r.evaluations;
    } else {
      const int k = c - nt;
      auto g = [&](double s) {
        Eigen::VectorXd du = Eigen::VectorXd::Zero(m);
        du[k] = s;
        return stacked(Eigen::VectorXd::Zero(nt), du);
      };
      const double size = model.input_scale()[k];
      const RiddersResult r = RiddersDerivative(g, options.ridders_initial_step * size, options.ridders);
      J.B.col(k) = r.derivative.head(nt);
      J.D.col(k) = r.derivative.tail(p);
      J.B_error.col(k) = r.error.head(nt);
      J.D_error.col(k) = r.error.tail(p);
      used[column] = r.evaluations;
    }
  });
  for (long e : used) J.evaluations += e;
  return J;
}

}  // namespace lvlin
