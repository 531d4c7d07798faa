#include "analysis/eigen_decomposition.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

// LAPACK (Fortran interface, as the OpenBLAS LAPACK the project links
// exports it; the two trailing arguments are the hidden lengths of the
// character arguments).
extern "C" void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda,
                       double* wr, double* wi, double* vl, const int* ldvl, double* vr,
                       const int* ldvr, double* work, const int* lwork, int* info, std::size_t,
                       std::size_t);

extern "C" void dgeevx_(const char* balanc, const char* jobvl, const char* jobvr, const char* sense,
                        const int* n, double* a, const int* lda, double* wr, double* wi, double* vl,
                        const int* ldvl, double* vr, const int* ldvr, int* ilo, int* ihi,
                        double* scale, double* abnrm, double* rconde, double* rcondv, double* work,
                        const int* lwork, int* iwork, int* info, std::size_t, std::size_t,
                        std::size_t, std::size_t);

// The steps of dgeevx, called one by one where the eigenvectors of A itself
// are not wanted (RunConditions below).
extern "C" void dgebal_(const char* job, const int* n, double* a, const int* lda, int* ilo, int* ihi,
                        double* scale, int* info, std::size_t);
extern "C" void dgehrd_(const int* n, const int* ilo, const int* ihi, double* a, const int* lda, double* tau,
                        double* work, const int* lwork, int* info);
extern "C" void dhseqr_(const char* job, const char* compz, const int* n, const int* ilo, const int* ihi,
                        double* h, const int* ldh, double* wr, double* wi, double* z, const int* ldz,
                        double* work, const int* lwork, int* info, std::size_t, std::size_t);
extern "C" void dtrevc3_(const char* side, const char* howmny, int* select, const int* n, const double* t,
                         const int* ldt, double* vl, const int* ldvl, double* vr, const int* ldvr, const int* mm,
                         int* m, double* work, const int* lwork, int* info, std::size_t, std::size_t);
extern "C" void dtrsna_(const char* job, const char* howmny, const int* select, const int* n, const double* t,
                        const int* ldt, const double* vl, const int* ldvl, const double* vr, const int* ldvr,
                        double* s, double* sep, const int* mm, int* m, double* work, const int* ldwork,
                        int* iwork, int* info, std::size_t, std::size_t);

namespace lvlin {

namespace {

using cd = std::complex<double>;

void CheckInput(const Eigen::MatrixXd& a, const char* who) {
  if (a.cols() != a.rows()) {
    throw std::invalid_argument(std::string(who) + ": A is " + std::to_string(a.rows()) + "x" +
                                std::to_string(a.cols()) + ", not square");
  }
  if (!a.allFinite()) throw std::invalid_argument(std::string(who) + ": A holds NaN or Inf");
}

// Step 1: LAPACK on a copy of a.
struct RawEigen {
  std::vector<double> wr, wi;
  Eigen::MatrixXd vl, vr;
  std::vector<double> rconde;  // filled by RunDgeevx
  double abnrm = 0.0;          // filled by RunDgeevx
};

void CheckInfo(int info, const char* routine, const char* who) {
  if (info > 0) {
    throw std::runtime_error(std::string(who) + ": the QR algorithm did not converge (LAPACK " +
                             routine + " info " + std::to_string(info) + ")");
  }
  if (info < 0) {
    throw std::logic_error(std::string(who) + ": LAPACK " + routine + " argument " +
                           std::to_string(-info) + " is invalid");
  }
}

// Eigenvalues only: dgeev without vectors (about half the time of dgeevx).
RawEigen RunDgeev(const Eigen::MatrixXd& a_in, const char* who) {
  const int n = static_cast<int>(a_in.rows());
  RawEigen out;
  out.wr.resize(n);
  out.wi.resize(n);
  Eigen::MatrixXd a = a_in;
  const char job = 'N';
  const int ldv = 1;
  double dummy = 0.0;
  int info = 0, lwork = -1;
  double query = 0.0;
  dgeev_(&job, &job, &n, a.data(), &n, out.wr.data(), out.wi.data(), &dummy, &ldv, &dummy, &ldv,
         &query, &lwork, &info, 1, 1);
  lwork = std::max(static_cast<int>(query), std::max(1, 4 * n));
  std::vector<double> work(static_cast<std::size_t>(lwork));
  dgeev_(&job, &job, &n, a.data(), &n, out.wr.data(), out.wi.data(), &dummy, &ldv, &dummy, &ldv,
         work.data(), &lwork, &info, 1, 1);
  CheckInfo(info, "dgeev", who);
  return out;
}

// Step 1 with the eigenvalue conditions: dgeevx with balancing (permutation
// and scaling, balanc = 'B', as dgeev does) and sense = 'E' (the reciprocal
// condition number of every eigenvalue of the balanced matrix, which needs
// both sets of eigenvectors). The vectors are of `a_in` (back-transformed).
RawEigen RunDgeevx(const Eigen::MatrixXd& a_in, const char* who) {
  const int n = static_cast<int>(a_in.rows());
  RawEigen out;
  out.wr.resize(n);
  out.wi.resize(n);
  out.rconde.resize(n);
  out.vl.resize(n, n);
  out.vr.resize(n, n);
  Eigen::MatrixXd a = a_in;
  std::vector<double> scale(n), rcondv(n);
  std::vector<int> iwork(static_cast<std::size_t>(std::max(1, 2 * n - 2)));
  int ilo = 0, ihi = 0, info = 0, lwork = -1;
  double query = 0.0;
  const char balanc = 'B', job = 'V', sense = 'E';
  auto call = [&](double* work) {
    dgeevx_(&balanc, &job, &job, &sense, &n, a.data(), &n, out.wr.data(), out.wi.data(),
            out.vl.data(), &n, out.vr.data(), &n, &ilo, &ihi, scale.data(), &out.abnrm,
            out.rconde.data(), rcondv.data(), work, &lwork, iwork.data(), &info, 1, 1, 1, 1);
  };
  call(&query);
  CheckInfo(info, "dgeevx", who);
  lwork = std::max(static_cast<int>(query), std::max(1, 3 * n));
  std::vector<double> work(static_cast<std::size_t>(lwork));
  call(work.data());
  CheckInfo(info, "dgeevx", who);
  return out;
}

// Eigenvalues and their reciprocal condition numbers as dgeevx (balanc =
// 'B', sense = 'E') computes them, without what only the eigenvectors of A
// need: balance (dgebal 'B'), reduce to Hessenberg form (dgehrd), the Schur
// form T without its vectors (dhseqr 'S', 'N'), the eigenvectors of T
// (dtrevc3, not back-transformed) and s_i from them (dtrsna 'E'). The
// eigenvalues are those of dgeevx (the same QR iteration on the same H); s_i
// is invariant under the orthogonal similarity, so it agrees with dgeevx's
// to round-off. About two thirds of dgeevx's time on a 1000-state model.
RawEigen RunConditions(const Eigen::MatrixXd& a_in, const char* who) {
  const int n = static_cast<int>(a_in.rows());
  RawEigen out;
  out.wr.resize(n);
  out.wi.resize(n);
  out.rconde.resize(n);
  Eigen::MatrixXd t = a_in;
  std::vector<double> scale(n), tau(static_cast<std::size_t>(std::max(1, n - 1)));
  int ilo = 0, ihi = 0, info = 0;
  const char both = 'B';
  dgebal_(&both, &n, t.data(), &n, &ilo, &ihi, scale.data(), &info, 1);
  CheckInfo(info, "dgebal", who);
  out.abnrm = t.cwiseAbs().colwise().sum().maxCoeff();
  int lwork = -1;
  double query = 0.0;
  dgehrd_(&n, &ilo, &ihi, t.data(), &n, tau.data(), &query, &lwork, &info);
  const char job = 'S', compz = 'N';
  double query_h = 0.0, dummy = 0.0;
  const int one = 1;
  dhseqr_(&job, &compz, &n, &ilo, &ihi, t.data(), &n, out.wr.data(), out.wi.data(), &dummy, &one, &query_h,
          &lwork, &info, 1, 1);
  lwork = std::max({static_cast<int>(query), static_cast<int>(query_h), n, 1});
  std::vector<double> work(static_cast<std::size_t>(lwork));
  dgehrd_(&n, &ilo, &ihi, t.data(), &n, tau.data(), work.data(), &lwork, &info);
  CheckInfo(info, "dgehrd", who);
  dhseqr_(&job, &compz, &n, &ilo, &ihi, t.data(), &n, out.wr.data(), out.wi.data(), &dummy, &one, work.data(),
          &lwork, &info, 1, 1);
  CheckInfo(info, "dhseqr", who);
  // The eigenvectors of T, then s_i.
  Eigen::MatrixXd vl(n, n), vr(n, n);
  const char all = 'A', values_only = 'E';
  int m = 0, lwork_v = -1;
  double query_v = 0.0;
  dtrevc3_(&both, &all, nullptr, &n, t.data(), &n, vl.data(), &n, vr.data(), &n, &n, &m, &query_v, &lwork_v,
           &info, 1, 1);
  lwork_v = std::max(static_cast<int>(query_v), 3 * n);
  std::vector<double> work_v(static_cast<std::size_t>(lwork_v));
  dtrevc3_(&both, &all, nullptr, &n, t.data(), &n, vl.data(), &n, vr.data(), &n, &n, &m, work_v.data(), &lwork_v,
           &info, 1, 1);
  CheckInfo(info, "dtrevc3", who);
  std::vector<double> sep(n);
  std::vector<int> iwork(1);
  dtrsna_(&values_only, &all, nullptr, &n, t.data(), &n, vl.data(), &n, vr.data(), &n, out.rconde.data(),
          sep.data(), &n, &m, &dummy, &one, iwork.data(), &info, 1, 1);
  CheckInfo(info, "dtrsna", who);
  return out;
}

// dgeev's real storage of complex vectors: for a pair (j, j+1) with wi(j) > 0,
// vector j is col(j) + i col(j+1) and vector j+1 its conjugate.
Eigen::MatrixXcd ComplexVectors(const Eigen::MatrixXd& v, const std::vector<double>& wi) {
  const Eigen::Index n = v.rows();
  Eigen::MatrixXcd out(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (wi[j] > 0.0 && j + 1 < n) {
      for (Eigen::Index k = 0; k < n; ++k) {
        out(k, j) = cd(v(k, j), v(k, j + 1));
        out(k, j + 1) = cd(v(k, j), -v(k, j + 1));
      }
      ++j;
    } else {
      out.col(j) = v.col(j).cast<cd>();
    }
  }
  return out;
}

double Norm1(const Eigen::MatrixXcd& m) {
  return m.size() ? m.cwiseAbs().colwise().sum().maxCoeff() : 0.0;
}

// ||W (V x) - x||_inf / ||x||_inf for a fixed x with distinct entries.
double BiorthogonalityError(const Eigen::MatrixXcd& w, const Eigen::MatrixXcd& v) {
  const Eigen::Index n = v.rows();
  Eigen::VectorXcd x(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k + 1) / static_cast<double>(n + 1);
    x(k) = cd(1.0 + t, 0.5 - t * t);
  }
  const Eigen::VectorXcd vx = v * x;
  const Eigen::VectorXcd r = w * vx - x;
  return r.cwiseAbs().maxCoeff() / x.cwiseAbs().maxCoeff();
}

}  // namespace

EigenDecomposition ComputeEigenDecomposition(const Eigen::MatrixXd& a) {
  constexpr const char* kWho = "ComputeEigenDecomposition";
  CheckInput(a, kWho);
  EigenDecomposition eig;
  const Eigen::Index n = a.rows();
  if (n == 0) return eig;

  // Step 1: eigenvalues, right and left eigenvectors (LAPACK).
  const RawEigen raw = RunDgeevx(a, kWho);
  eig.values.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) eig.values(i) = cd(raw.wr[i], raw.wi[i]);
  eig.value_rcond = Eigen::Map<const Eigen::VectorXd>(raw.rconde.data(), n);
  eig.balanced_norm_1 = raw.abnrm;
  eig.right = ComplexVectors(raw.vr, raw.wi);
  const Eigen::MatrixXcd u = ComplexVectors(raw.vl, raw.wi);

  // Step 2: rows of V^{-1} from the left eigenvectors, w_i = u_i^H / (u_i^H v_i).
  Eigen::MatrixXcd w = u.adjoint();
  bool usable = true;
  for (Eigen::Index i = 0; i < n; ++i) {
    const cd s = w.row(i) * eig.right.col(i);
    if (!(std::abs(s) > 0.0)) {
      usable = false;
      break;
    }
    w.row(i) /= s;
  }
  const double norm_v = Norm1(eig.right);
  double rcond = usable ? 1.0 / (norm_v * Norm1(w)) : 0.0;
  if (!std::isfinite(rcond)) rcond = 0.0;

  // Step 3: W V = I, probed; the explicit inverse where it fails or where V
  // is near singular (there the decision is the LU estimate's, as before).
  if (!(rcond > EigenDecomposition::kDefectiveRcond) ||
      !(BiorthogonalityError(w, eig.right) <= EigenDecomposition::kBiorthogonalityTol)) {
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(eig.right);
    if (!(lu.rcond() > EigenDecomposition::kDefectiveRcond)) return eig;
    w = lu.inverse();
    rcond = 1.0 / (norm_v * Norm1(w));
    eig.left_from_inverse = true;
  }
  eig.left = std::move(w);
  eig.rcond = rcond;
  return eig;
}

Eigen::VectorXcd ComputeEigenvalues(const Eigen::MatrixXd& a) {
  constexpr const char* kWho = "ComputeEigenvalues";
  CheckInput(a, kWho);
  const Eigen::Index n = a.rows();
  Eigen::VectorXcd values(n);
  if (n == 0) return values;
  const RawEigen raw = RunDgeev(a, kWho);
  for (Eigen::Index i = 0; i < n; ++i) values(i) = cd(raw.wr[i], raw.wi[i]);
  return values;
}

EigenvalueConditions ComputeEigenvalueConditions(const Eigen::MatrixXd& a) {
  constexpr const char* kWho = "ComputeEigenvalueConditions";
  CheckInput(a, kWho);
  const Eigen::Index n = a.rows();
  EigenvalueConditions out;
  out.values.resize(n);
  out.rcond.resize(n);
  if (n == 0) return out;
  const RawEigen raw = RunConditions(a, kWho);
  for (Eigen::Index i = 0; i < n; ++i) out.values(i) = cd(raw.wr[i], raw.wi[i]);
  out.rcond = Eigen::Map<const Eigen::VectorXd>(raw.rconde.data(), n);
  out.balanced_norm_1 = raw.abnrm;
  return out;
}

void CheckEigenDecompositionOf(const Eigen::MatrixXd& a, const EigenDecomposition& eig,
                               const char* who) {
  const Eigen::Index n = a.rows();
  const bool sizes_ok = a.cols() == n && eig.values.size() == n && eig.right.rows() == n &&
                        eig.right.cols() == n &&
                        (eig.left.size() == 0 || (eig.left.rows() == n && eig.left.cols() == n));
  if (!sizes_ok) {
    throw std::invalid_argument(std::string(who) + ": the eigendecomposition has " +
                                std::to_string(eig.values.size()) + " eigenvalues, A has " +
                                std::to_string(n) + " states");
  }
  if (n == 0) return;
  // Every eigenpair at once: r = A (V x) - V (Lambda x) for a fixed x with
  // |x_i| <= 1 and unit columns of V, so ||r||_inf <= (||A|| + max |lambda|) eps n.
  Eigen::VectorXcd x(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k + 1) / static_cast<double>(n + 1);
    x(k) = cd(1.0 - 0.5 * t, 0.5 * t);
  }
  const Eigen::VectorXcd vx = eig.right * x;
  const Eigen::VectorXd vx_re = vx.real(), vx_im = vx.imag();
  const Eigen::VectorXd av_re = a * vx_re, av_im = a * vx_im;
  const Eigen::VectorXcd r = av_re.cast<cd>() + cd(0.0, 1.0) * av_im.cast<cd>() - eig.right * eig.values.cwiseProduct(x);
  const double norm_a = a.cwiseAbs().colwise().sum().maxCoeff();
  const double scale =
      (norm_a + eig.values.cwiseAbs().maxCoeff()) * std::sqrt(static_cast<double>(n));
  const double residual = r.cwiseAbs().maxCoeff();
  if (!(residual <= 1e-10 * scale)) {
    throw std::invalid_argument(std::string(who) +
                                ": the eigendecomposition is not of this model's A (residual " +
                                std::to_string(residual / scale) + " relative, more than 1e-10)");
  }
}

}  // namespace lvlin
