#pragma once
// Solves of the shifted matrix (s I - A) for a real A that is bordered block
// diagonal, by the Schur complement of the border, for many complex shifts s
// (the frequency response of a large flexible model, s = j omega).
//
// Structure. A flexible launcher's A is, after a symmetric permutation P,
//
//   P A P^T = [ A_dd  A_db ]     A_dd = diag(A_11, ..., A_KK)  (n_d x n_d)
//             [ A_bd  A_bb ]     A_db  n_d x m,  A_bd  m x n_d,  A_bb  m x m
//
// with many small diagonal blocks A_kk (the 2 x 2 modal blocks of the
// bending modes in generalised coordinates, size <= max_block) and a border
// of m states (rigid body, nozzle, actuators, controller) coupled to all of
// them. FindBorderedStructure finds the border from the sparsity pattern of
// A alone: on the graph with an edge i - j wherever a_ij or a_ji is a
// structural nonzero (i != j), it moves the state of highest remaining
// degree into the border (ties: lowest index), greedily, until the graph of
// the remaining states splits into connected components of at most
// max_block states; those components are the blocks. It gives up (no
// structure) when the border would exceed max_border states.
//
// Method, per shift s, with M_dd = s I - A_dd, M_bb = s I - A_bb:
//   1. LU with partial pivoting of each block s I - A_kk (dense, tiny).
//   2. W = M_dd^{-1} A_db, blockwise (n_d x m, O(n_d m max_block)).
//   3. Schur complement S = M_bb - A_bd W (m x m): one real-by-complex
//      matrix product, O(n_d m^2), the dominant cost, done by Eigen's GEMM.
//   4. Rows of S equilibrated (divided by their largest modulus), LU with
//      partial pivoting of S.
//   5. For a right-hand side R = [R_d; R_b]: Y = M_dd^{-1} R_d,
//      x_b = S^{-1} (R_b + A_bd Y), x_d = Y + W x_b. O(n (m + max_block) r).
// Work per shift O(n m^2 + n m max_block) against O(n^3) for a dense LU;
// memory O(nnz(A) + n m) (A_db and A_bd are held dense, W per shift), no
// n x n array. det(s I - A) = det(M_dd) det(S), so with every block
// regular, S is singular exactly where s is an eigenvalue of A.
//
// Block elimination is stable when the blocks are well conditioned at s,
// which holds for damped modes (the condition of a modal block at its
// resonance is about 1 / zeta). A block that is singular to working
// precision at s (an undamped mode exactly at its frequency, or an
// isolated integrator at s = 0) makes the elimination impossible although
// s I - A may be regular: Factor::status() then says kSingularBlock and the
// caller must use another method at that s (FrequencyResponseEvaluator uses
// its sparse LU there).
//
// Thread safety: const member functions may be called concurrently; every
// Factor owns its numbers.

#include <complex>
#include <optional>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace lvlin {

/// A border and the diagonal blocks left when it is removed; state indices
/// 0-based, each list ascending; blocks ordered by their first state. Every
/// state is in the border or in exactly one block.
struct BorderedStructure {
  std::vector<int> border;
  std::vector<std::vector<int>> blocks;
  /// Largest block size (0 if there are no blocks).
  int max_block_size() const;
};

struct BorderedStructureLimits {
  /// Largest diagonal block allowed (the 2 x 2 modal blocks fit).
  int max_block = 8;
  /// Largest border allowed; detection gives up beyond it.
  int max_border = 0;
};

/// The default border limit for n states: min(n / 4, ceil(factor sqrt(n))),
/// so the Schur complement's O(n m^2) per shift stays below O(factor^2 n^2)
/// (the cost of one Hessenberg solve) and the border stays a minority.
/// n = 1000, factor 4: 127 states.
int DefaultMaxBorder(int n, double factor = 4.0);

/// The bordered block-diagonal structure of the square matrix `a`'s pattern
/// (structural nonzeros: explicitly stored entries, whatever their value),
/// or std::nullopt when it needs more than limits.max_border border states.
/// O(nnz + n) memory, O(nnz + n * border) time when the degrees separate
/// border from blocks (a component search per border state otherwise).
/// Throws std::invalid_argument if `a` is not square or max_block < 1.
std::optional<BorderedStructure> FindBorderedStructure(const Eigen::SparseMatrix<double>& a,
                                                       const BorderedStructureLimits& limits);

class ShiftedBorderedSchur {
 public:
  /// Keeps A's blocks, border rows and columns in the permuted order. Throws
  /// std::invalid_argument if `a` is not square, if `structure` does not
  /// partition its states, or if a nonzero of A couples two different blocks.
  ShiftedBorderedSchur(const Eigen::SparseMatrix<double>& a, BorderedStructure structure);

  /// The factors of (s I - A) for one shift s.
  class Factor {
   public:
    enum class Status {
      kOk,
      kSingularBlock,   ///< a block s I - A_kk is singular to working precision
      kSingularBorder,  ///< S has an exactly zero pivot: s is an eigenvalue
    };
    Status status() const { return status_; }
    bool ok() const { return status_ == Status::kOk; }
    /// min |U_kk| / max |U_kk| of the row-equilibrated Schur complement's LU
    /// (1 for an empty border, 0 unless ok()).
    double border_rcond() const { return border_rcond_; }
    /// Overwrites X (n x r, original state order) with (s I - A)^{-1} X.
    /// Throws std::logic_error unless ok(), std::invalid_argument for a wrong
    /// row count.
    void Solve(Eigen::MatrixXcd& x) const;

   private:
    friend class ShiftedBorderedSchur;
    explicit Factor(const ShiftedBorderedSchur* owner) : owner_(owner) {}
    // Y^T := (M_dd^{-1} Y)^T for Yt (r x n_d): block k's unknowns are the
    // columns offset_k .. offset_k + size_k - 1.
    void SolveBlocksTransposed(Eigen::MatrixXcd& yt) const;

    const ShiftedBorderedSchur* owner_;
    Status status_ = Status::kOk;
    double border_rcond_ = 1.0;
    std::vector<std::complex<double>> block_lu_;  // per block, size^2, column-major
    std::vector<int> block_pivot_;                // per block row: row swapped with
    Eigen::MatrixXcd wt_;                         // W^T, m x n_d
    Eigen::VectorXd row_scale_;                   // 1 / max |S(i, :)|
    Eigen::PartialPivLU<Eigen::MatrixXcd> s_lu_;  // of diag(row_scale) S
  };

  Factor FactorAt(std::complex<double> s) const;

  int size() const { return n_; }
  const BorderedStructure& structure() const { return structure_; }
  int border_size() const { return static_cast<int>(structure_.border.size()); }
  /// Bytes held by this object (blocks, dense border rows and columns,
  /// permutation), excluding per-shift factors.
  size_t memory_bytes() const;
  /// Bytes of one Factor (per-shift scratch): the block LUs, W and S.
  size_t factor_bytes() const;

 private:
  int n_ = 0, nd_ = 0, m_ = 0;
  BorderedStructure structure_;
  std::vector<int> perm_;          // permuted position p holds state perm_[p]
  std::vector<int> block_offset_;  // first permuted position of each block (+ n_d at the end)
  std::vector<int> lu_offset_;     // first entry of each block in the block arrays
  std::vector<double> block_a_;    // A_kk, column-major, concatenated
  Eigen::MatrixXd a_db_t_;         // A_db^T, m x n_d
  Eigen::MatrixXd a_bd_;           // A_bd, m x n_d
  Eigen::MatrixXd a_bb_;           // A_bb, m x m
};

}  // namespace lvlin
