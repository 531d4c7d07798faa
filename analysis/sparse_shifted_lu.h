#pragma once
// Sparse LU factorisations of the shifted matrix (s I - A) for many complex
// shifts s of one real sparse A: the frequency response of a large model
// (s = j omega, one factorisation per frequency) and shift-invert eigen
// solves (s = sigma, one factorisation per shift).
//
// | matrix | rows x cols | meaning                                 |
// |--------|-------------|-----------------------------------------|
// | A      | n x n       | real, sparse (Eigen column-major, int)  |
// | X, R   | n x r       | complex right-hand sides / solutions    |
//
// Method: KLU (Davis & Palamadai Natarajan, "Algorithm 907: KLU, a direct
// sparse solver for circuit simulation problems", ACM TOMS 37(3), 2010),
// complex version (klu_z_*). The symbolic analysis (block triangular form,
// AMD fill-reducing ordering of the pattern of A plus its diagonal) depends
// on the pattern only, so it is done ONCE in the constructor and reused for
// every shift; each shift then costs one numeric factorisation with partial
// pivoting (threshold, diagonal preference) and row scaling. AMD orders the
// dense rows and columns of a flexible launcher model (rigid body, nozzle,
// actuator and controller states coupled to every mode) last, so the fill
// stays within those rows and columns: memory and work O(nnz(A)) for a
// bordered block-diagonal A.
//
// Thread safety: const member functions may be called concurrently; every
// factorisation owns its numeric object and KLU control block.

#include <complex>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace lvlin {

class ShiftedSparseLu {
 public:
  /// Analyses the pattern of A (plus the diagonal). Throws std::invalid_argument
  /// if A is not square and std::runtime_error if KLU's analysis fails.
  explicit ShiftedSparseLu(const Eigen::SparseMatrix<double>& a);
  ~ShiftedSparseLu();
  ShiftedSparseLu(const ShiftedSparseLu&) = delete;
  ShiftedSparseLu& operator=(const ShiftedSparseLu&) = delete;

  /// The numeric LU factors of (s I - A) for one shift s.
  class Factor {
   public:
    ~Factor();
    Factor(Factor&& other) noexcept;
    Factor& operator=(Factor&& other) noexcept;
    Factor(const Factor&) = delete;

    /// False if KLU met an exactly zero pivot (s is an eigenvalue of A to
    /// working precision); Solve must not be called then.
    bool ok() const { return numeric_ != nullptr; }
    /// KLU's cheap reciprocal condition estimate min|U_kk| / max|U_kk|
    /// (of the row-scaled matrix); 0 when !ok().
    double rcond() const { return rcond_; }
    /// Nonzeros of the L and U factors (with their diagonals).
    long lu_nonzeros() const;
    /// Overwrites X (n x r) with (s I - A)^{-1} X.
    void Solve(Eigen::MatrixXcd& x) const;

   private:
    friend class ShiftedSparseLu;
    Factor(const ShiftedSparseLu* owner, void* numeric, double rcond)
        : owner_(owner), numeric_(numeric), rcond_(rcond) {}
    const ShiftedSparseLu* owner_;
    void* numeric_;  // klu_numeric*
    double rcond_;
  };

  /// Factorises (s I - A) reusing the symbolic analysis.
  Factor FactorAt(std::complex<double> s) const;

  /// (s I - A) X, for residuals.
  Eigen::MatrixXcd Apply(std::complex<double> s, const Eigen::MatrixXcd& x) const;

  /// A itself (for extended-precision residuals).
  const Eigen::SparseMatrix<double>& matrix() const { return a_; }

  int size() const { return n_; }
  /// Entries of the analysed pattern (nnz of A plus missing diagonal entries).
  long pattern_nonzeros() const { return static_cast<long>(row_index_.size()); }
  /// KLU's estimate, from the ordering, of nnz(L) + nnz(U).
  double estimated_lu_nonzeros() const;
  /// ||A||_1 (largest column sum of |a_ij|).
  double norm1() const { return norm1_; }
  /// Bytes held by this object (pattern, values, symbolic analysis).
  size_t memory_bytes() const;

 private:
  int n_ = 0;
  std::vector<int> col_start_, row_index_;  // CSC pattern of s I - A
  std::vector<double> minus_a_;             // values of -A on that pattern
  std::vector<int> diag_pos_;               // position of (k, k) in the pattern
  Eigen::SparseMatrix<double> a_;           // A, for Apply
  double norm1_ = 0.0;
  void* symbolic_ = nullptr;  // klu_symbolic*
};

}  // namespace lvlin
