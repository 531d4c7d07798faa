#include "models/transfer_function.h"

#include <cmath>
#include <sstream>

#include "lib/balance.h"
#include "lib/format_number.h"

namespace lvlin {
namespace {


void CheckFiniteCoefficients(const std::vector<double>& p, const char* which, const InputLocation& where) {
  for (size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i]))
      throw InputError(where, std::string(which) + " coefficient " + std::to_string(i) +
                                  " is not finite");
}

std::vector<double> Multiply(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) return {};
  std::vector<double> c(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

void CheckPositive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw InputError(std::string(what) + " must be positive, got " + FormatNumber(v));
}

}  // namespace

SisoStateSpace Realize(const TransferFunction& tf, const InputLocation& where) {
  CheckFiniteCoefficients(tf.num, "numerator", where);
  CheckFiniteCoefficients(tf.den, "denominator", where);
  if (tf.den.empty()) throw InputError(where, "transfer function denominator is empty");
  if (tf.den.front() == 0.0)
    throw InputError(where, "transfer function denominator's leading coefficient is 0");
  size_t first = 0;
  while (first < tf.num.size() && tf.num[first] == 0.0) ++first;
  std::vector<double> num(tf.num.begin() + static_cast<std::ptrdiff_t>(first), tf.num.end());
  const size_t n = tf.den.size() - 1;
  if (num.size() > n + 1)
    throw InputError(where, "transfer function is improper: numerator degree " +
                                std::to_string(num.size() - 1) + " exceeds denominator degree " +
                                std::to_string(n));
  const double a0 = tf.den.front();
  std::vector<double> a(n + 1), b(n + 1, 0.0);
  for (size_t i = 0; i <= n; ++i) a[i] = tf.den[i] / a0;
  for (size_t i = 0; i < num.size(); ++i) b[n + 1 - num.size() + i] = num[i] / a0;

  SisoStateSpace ss;
  ss.D = b[0];
  ss.A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  ss.B = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  ss.C = Eigen::RowVectorXd::Zero(static_cast<Eigen::Index>(n));
  if (n == 0) return ss;
  const auto N = static_cast<Eigen::Index>(n);
  for (Eigen::Index i = 0; i + 1 < N; ++i) ss.A(i, i + 1) = 1.0;
  for (Eigen::Index j = 0; j < N; ++j) {
    // Last row: -a_n ... -a_1; C: c_n ... c_1 with c_k = b_k - D a_k.
    const size_t k = n - static_cast<size_t>(j);
    ss.A(N - 1, j) = -a[k];
    ss.C(j) = b[k] - ss.D * a[k];
  }
  ss.B(N - 1) = 1.0;
  return ss;
}

Eigen::VectorXd BalancingScale(const SisoStateSpace& ss) {
  const Eigen::Index n = ss.order();
  if (n == 0) return Eigen::VectorXd();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n + 1, n + 1);
  m.topLeftCorner(n, n) = ss.A;
  m.topRightCorner(n, 1) = ss.B;
  m.bottomLeftCorner(1, n) = ss.C;
  const Eigen::VectorXd d = BalanceInPlace(m);
  // Relative to the input and output's scale (a power of two over a power
  // of two: exact).
  return d.head(n) / d(n);
}

std::complex<double> Evaluate(const TransferFunction& tf, std::complex<double> s) {
  auto horner = [&](const std::vector<double>& p) {
    std::complex<double> v = 0.0;
    for (double c : p) v = v * s + c;
    return v;
  };
  return horner(tf.num) / horner(tf.den);
}

std::complex<double> Evaluate(const SisoStateSpace& ss, std::complex<double> s) {
  const Eigen::Index n = ss.A.rows();
  if (n == 0) return ss.D;
  const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(n, n) - ss.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(ss.B.cast<std::complex<double>>().eval());
  return (ss.C.cast<std::complex<double>>() * x)(0) + ss.D;
}

TransferFunction Gain(double k) { return {{k}, {1.0}}; }

TransferFunction Cascade(const TransferFunction& a, const TransferFunction& b) {
  return {Multiply(a.num, b.num), Multiply(a.den, b.den)};
}

TransferFunction Pd(double kp, double kd, double tau) {
  if (tau < 0.0 || !std::isfinite(tau))
    throw InputError("derivative filter time constant must be >= 0, got " + FormatNumber(tau));
  if (tau == 0.0) {
    if (kd != 0.0)
      throw InputError("an unfiltered derivative (tau = 0) is improper; give a filter time constant");
    return Gain(kp);
  }
  return {{kp * tau + kd, kp}, {tau, 1.0}};
}

TransferFunction Pid(double kp, double ki, double kd, double tau) {
  if (tau < 0.0 || !std::isfinite(tau))
    throw InputError("derivative filter time constant must be >= 0, got " + FormatNumber(tau));
  if (tau == 0.0) {
    if (kd != 0.0)
      throw InputError("an unfiltered derivative (tau = 0) is improper; give a filter time constant");
    return {{kp, ki}, {1.0, 0.0}};
  }
  return {{kp * tau + kd, kp + ki * tau, ki}, {tau, 1.0, 0.0}};
}

TransferFunction FirstOrderLag(double tau) {
  CheckPositive(tau, "lag time constant");
  return {{1.0}, {tau, 1.0}};
}

TransferFunction SecondOrderFilter(double wn, double zn, double wd, double zd) {
  CheckPositive(wn, "filter numerator frequency");
  CheckPositive(wd, "filter denominator frequency");
  CheckPositive(zd, "filter denominator damping");
  if (!(zn >= 0.0) || !std::isfinite(zn))
    throw InputError("filter numerator damping must be >= 0, got " + FormatNumber(zn));
  return {{1.0 / (wn * wn), 2.0 * zn / wn, 1.0}, {1.0 / (wd * wd), 2.0 * zd / wd, 1.0}};
}

TransferFunction Notch(double w, double zeta_num, double zeta_den) {
  return SecondOrderFilter(w, zeta_num, w, zeta_den);
}

TransferFunction LowPass2(double w, double zeta) {
  CheckPositive(w, "low-pass frequency");
  CheckPositive(zeta, "low-pass damping");
  return {{w * w}, {1.0, 2.0 * zeta * w, w * w}};
}

}  // namespace lvlin
