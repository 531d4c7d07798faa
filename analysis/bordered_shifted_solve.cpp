#include "analysis/bordered_shifted_solve.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace lvlin {

namespace {

using cd = std::complex<double>;

void CheckSquare(const Eigen::SparseMatrix<double>& a, const char* who) {
  if (a.rows() != a.cols()) {
    throw std::invalid_argument(std::string(who) + ": A is " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()) + ", not square");
  }
}

// Symmetrised pattern of A without its diagonal, as compressed rows.
struct Adjacency {
  std::vector<int> start, index;
  int degree(int i) const { return start[i + 1] - start[i]; }
};

Adjacency SymmetricPattern(const Eigen::SparseMatrix<double>& a) {
  const int n = static_cast<int>(a.rows());
  std::vector<std::vector<int>> rows(n);
  for (int j = 0; j < n; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it) {
      const int i = static_cast<int>(it.row());
      if (i == j) continue;
      rows[i].push_back(j);
      rows[j].push_back(i);
    }
  }
  Adjacency g;
  g.start.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    std::sort(rows[i].begin(), rows[i].end());
    rows[i].erase(std::unique(rows[i].begin(), rows[i].end()), rows[i].end());
    g.start[i + 1] = g.start[i] + static_cast<int>(rows[i].size());
  }
  g.index.reserve(g.start[n]);
  for (auto& r : rows) {
    g.index.insert(g.index.end(), r.begin(), r.end());
    std::vector<int>().swap(r);
  }
  return g;
}

}  // namespace

int BorderedStructure::max_block_size() const {
  size_t b = 0;
  for (const auto& blk : blocks) b = std::max(b, blk.size());
  return static_cast<int>(b);
}

int DefaultMaxBorder(int n, double factor) {
  if (n <= 0) return 0;
  const int by_sqrt = static_cast<int>(std::ceil(factor * std::sqrt(static_cast<double>(n))));
  return std::max(0, std::min(n / 4, by_sqrt));
}

std::optional<BorderedStructure> FindBorderedStructure(const Eigen::SparseMatrix<double>& a,
                                                       const BorderedStructureLimits& limits) {
  CheckSquare(a, "FindBorderedStructure");
  if (limits.max_block < 1) {
    throw std::invalid_argument("FindBorderedStructure: max_block must be at least 1, got " +
                                std::to_string(limits.max_block));
  }
  const int n = static_cast<int>(a.rows());
  // Cheap necessary condition: every structural nonzero lies in a block
  // (at most n * max_block of them) or in a border row or column.
  const double bound = static_cast<double>(n) * (limits.max_block + 2.0 * limits.max_border);
  if (static_cast<double>(a.nonZeros()) > bound) return std::nullopt;

  const Adjacency g = SymmetricPattern(a);
  std::vector<int> degree(n);  // among the states not (yet) in the border
  for (int i = 0; i < n; ++i) degree[i] = g.degree(i);
  std::vector<char> in_border(n, 0);
  std::vector<int> border;
  const auto move_to_border = [&](int v) {
    in_border[v] = 1;
    border.push_back(v);
    for (int k = g.start[v]; k < g.start[v + 1]; ++k) --degree[g.index[k]];
  };

  std::vector<int> component(n), comp_size, queue;
  queue.reserve(n);
  while (true) {
    int best = -1;
    for (int i = 0; i < n; ++i) {
      if (!in_border[i] && (best < 0 || degree[i] > degree[best])) best = i;
    }
    if (best < 0) break;  // every state is in the border
    if (degree[best] < limits.max_block) {
      // No state can alone prove a block too large: label the components.
      std::fill(component.begin(), component.end(), -1);
      comp_size.clear();
      for (int root = 0; root < n; ++root) {
        if (in_border[root] || component[root] >= 0) continue;
        const int c = static_cast<int>(comp_size.size());
        queue.assign(1, root);
        component[root] = c;
        for (size_t q = 0; q < queue.size(); ++q) {
          const int v = queue[q];
          for (int k = g.start[v]; k < g.start[v + 1]; ++k) {
            const int u = g.index[k];
            if (!in_border[u] && component[u] < 0) {
              component[u] = c;
              queue.push_back(u);
            }
          }
        }
        comp_size.push_back(static_cast<int>(queue.size()));
      }
      best = -1;
      for (int i = 0; i < n; ++i) {
        if (in_border[i] || comp_size[component[i]] <= limits.max_block) continue;
        if (best < 0 || degree[i] > degree[best]) best = i;
      }
      if (best < 0) {  // every component is small: done
        BorderedStructure st;
        st.border = border;
        std::sort(st.border.begin(), st.border.end());
        st.blocks.resize(comp_size.size());
        for (int i = 0; i < n; ++i) {
          if (!in_border[i]) st.blocks[component[i]].push_back(i);  // ascending, by first state
        }
        return st;
      }
    }
    if (static_cast<int>(border.size()) >= limits.max_border) return std::nullopt;
    move_to_border(best);
  }
  BorderedStructure st;
  st.border = border;
  std::sort(st.border.begin(), st.border.end());
  return st;
}

ShiftedBorderedSchur::ShiftedBorderedSchur(const Eigen::SparseMatrix<double>& a,
                                           BorderedStructure structure)
    : n_(static_cast<int>(a.rows())), structure_(std::move(structure)) {
  CheckSquare(a, "ShiftedBorderedSchur");
  m_ = static_cast<int>(structure_.border.size());
  nd_ = n_ - m_;
  std::vector<int> pos(n_, -1), block_of(n_, -1);
  perm_.reserve(n_);
  block_offset_.push_back(0);
  lu_offset_.push_back(0);
  const auto place = [&](int state) {
    if (state < 0 || state >= n_ || pos[state] >= 0) {
      throw std::invalid_argument("ShiftedBorderedSchur: state " + std::to_string(state) +
                                  " is out of range or listed twice in the structure");
    }
    pos[state] = static_cast<int>(perm_.size());
    perm_.push_back(state);
  };
  for (size_t k = 0; k < structure_.blocks.size(); ++k) {
    const auto& blk = structure_.blocks[k];
    if (blk.empty()) throw std::invalid_argument("ShiftedBorderedSchur: empty block");
    for (int state : blk) {
      place(state);
      block_of[state] = static_cast<int>(k);
    }
    const int b = static_cast<int>(blk.size());
    block_offset_.push_back(block_offset_.back() + b);
    lu_offset_.push_back(lu_offset_.back() + b * b);
  }
  for (int state : structure_.border) place(state);
  if (static_cast<int>(perm_.size()) != n_ || block_offset_.back() != nd_) {
    throw std::invalid_argument("ShiftedBorderedSchur: the structure covers " +
                                std::to_string(perm_.size()) + " of " + std::to_string(n_) +
                                " states");
  }
  block_a_.assign(lu_offset_.back(), 0.0);
  a_db_t_ = Eigen::MatrixXd::Zero(m_, nd_);
  a_bd_ = Eigen::MatrixXd::Zero(m_, nd_);
  a_bb_ = Eigen::MatrixXd::Zero(m_, m_);
  for (int j = 0; j < n_; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it) {
      const int i = static_cast<int>(it.row());
      const int pi = pos[i], pj = pos[j];
      if (pi < nd_ && pj < nd_) {
        const int k = block_of[i];
        if (block_of[j] != k) {
          throw std::invalid_argument("ShiftedBorderedSchur: A(" + std::to_string(i) + ", " +
                                      std::to_string(j) + ") couples two blocks");
        }
        const int off = block_offset_[k], b = block_offset_[k + 1] - off;
        block_a_[lu_offset_[k] + (pj - off) * b + (pi - off)] += it.value();
      } else if (pi < nd_) {
        a_db_t_(pj - nd_, pi) += it.value();
      } else if (pj < nd_) {
        a_bd_(pi - nd_, pj) += it.value();
      } else {
        a_bb_(pi - nd_, pj - nd_) += it.value();
      }
    }
  }
}

ShiftedBorderedSchur::Factor ShiftedBorderedSchur::FactorAt(std::complex<double> s) const {
  Factor f(this);
  // 1. Each block s I - A_kk: LU with partial pivoting, rows swapped in full.
  f.block_lu_.resize(block_a_.size());
  f.block_pivot_.resize(nd_);
  const int num_blocks = static_cast<int>(block_offset_.size()) - 1;
  for (int k = 0; k < num_blocks; ++k) {
    const int off = block_offset_[k], b = block_offset_[k + 1] - off;
    cd* lu = f.block_lu_.data() + lu_offset_[k];
    const double* ak = block_a_.data() + lu_offset_[k];
    double norm1 = 0.0;
    for (int c = 0; c < b; ++c) {
      double col = 0.0;
      for (int r = 0; r < b; ++r) {
        lu[c * b + r] = -ak[c * b + r];
        if (r == c) lu[c * b + r] += s;
        col += std::abs(lu[c * b + r]);
      }
      norm1 = std::max(norm1, col);
    }
    const double tiny = 8.0 * b * std::numeric_limits<double>::epsilon() * norm1;
    for (int kk = 0; kk < b; ++kk) {
      int p = kk;
      for (int r = kk + 1; r < b; ++r) {
        if (std::abs(lu[kk * b + r]) > std::abs(lu[kk * b + p])) p = r;
      }
      f.block_pivot_[off + kk] = p;
      if (p != kk) {
        for (int c = 0; c < b; ++c) std::swap(lu[c * b + kk], lu[c * b + p]);
      }
      const cd pivot = lu[kk * b + kk];
      if (!(std::abs(pivot) > tiny)) {
        f.status_ = Factor::Status::kSingularBlock;
        f.border_rcond_ = 0.0;
        return f;
      }
      const cd inv = 1.0 / pivot;
      for (int r = kk + 1; r < b; ++r) lu[kk * b + r] *= inv;
      for (int c = kk + 1; c < b; ++c) {
        const cd u = lu[c * b + kk];
        if (u == 0.0) continue;
        for (int r = kk + 1; r < b; ++r) lu[c * b + r] -= lu[kk * b + r] * u;
      }
    }
  }
  if (m_ == 0) return f;
  // 2. W^T = (M_dd^{-1} A_db)^T, blockwise.
  f.wt_ = a_db_t_.cast<cd>();
  f.SolveBlocksTransposed(f.wt_);
  // 3. S = s I - A_bb - A_bd W: real times complex as two real GEMMs.
  Eigen::MatrixXd sr = -a_bb_;
  Eigen::MatrixXd si(m_, m_);
  {
    const Eigen::MatrixXd w_part = f.wt_.real();
    sr.noalias() -= a_bd_ * w_part.transpose();
  }
  {
    const Eigen::MatrixXd w_part = f.wt_.imag();
    si.noalias() = -(a_bd_ * w_part.transpose());
  }
  Eigen::MatrixXcd schur(m_, m_);
  schur.real() = sr;
  schur.imag() = si;
  schur.diagonal().array() += s;
  // 4. Row equilibration, LU with partial pivoting.
  f.row_scale_.resize(m_);
  for (int i = 0; i < m_; ++i) {
    const double r = schur.row(i).cwiseAbs().maxCoeff();
    if (!(r > 0.0) || !std::isfinite(r)) {
      f.status_ = Factor::Status::kSingularBorder;
      f.border_rcond_ = 0.0;
      return f;
    }
    f.row_scale_(i) = 1.0 / r;
  }
  schur = f.row_scale_.asDiagonal() * schur;
  f.s_lu_.compute(schur);
  const Eigen::VectorXd u = f.s_lu_.matrixLU().diagonal().cwiseAbs();
  const double u_min = u.minCoeff(), u_max = u.maxCoeff();
  if (!(u_min > 0.0) || !std::isfinite(u_max)) {
    f.status_ = Factor::Status::kSingularBorder;
    f.border_rcond_ = 0.0;
    return f;
  }
  f.border_rcond_ = u_min / u_max;
  return f;
}

void ShiftedBorderedSchur::Factor::SolveBlocksTransposed(Eigen::MatrixXcd& yt) const {
  const auto& offsets = owner_->block_offset_;
  const int num_blocks = static_cast<int>(offsets.size()) - 1;
  for (int k = 0; k < num_blocks; ++k) {
    const int off = offsets[k], b = offsets[k + 1] - off;
    const cd* lu = block_lu_.data() + owner_->lu_offset_[k];
    for (int kk = 0; kk < b; ++kk) {
      const int p = block_pivot_[off + kk];
      if (p != kk) yt.col(off + kk).swap(yt.col(off + p));
    }
    for (int i = 1; i < b; ++i) {
      for (int kk = 0; kk < i; ++kk) {
        const cd l = lu[kk * b + i];
        if (l != 0.0) yt.col(off + i) -= l * yt.col(off + kk);
      }
    }
    for (int i = b - 1; i >= 0; --i) {
      for (int kk = i + 1; kk < b; ++kk) {
        const cd u = lu[kk * b + i];
        if (u != 0.0) yt.col(off + i) -= u * yt.col(off + kk);
      }
      yt.col(off + i) *= 1.0 / lu[i * b + i];
    }
  }
}

void ShiftedBorderedSchur::Factor::Solve(Eigen::MatrixXcd& x) const {
  const int n = owner_->n_, nd = owner_->nd_, m = owner_->m_;
  if (x.rows() != n) {
    throw std::invalid_argument("ShiftedBorderedSchur::Factor::Solve: " +
                                std::to_string(x.rows()) + " rows, expected " +
                                std::to_string(n));
  }
  if (!ok()) throw std::logic_error("ShiftedBorderedSchur::Factor::Solve: not factorised (singular)");
  const Eigen::Index r = x.cols();
  if (n == 0 || r == 0) return;
  const std::vector<int>& perm = owner_->perm_;
  Eigen::MatrixXcd yt(r, nd), xb(m, r);
  for (int p = 0; p < nd; ++p) yt.col(p) = x.row(perm[p]).transpose();
  for (int q = 0; q < m; ++q) xb.row(q) = x.row(perm[nd + q]);
  // Y = M_dd^{-1} R_d
  SolveBlocksTransposed(yt);
  if (m > 0) {
    // x_b = S^{-1} (R_b + A_bd Y)
    {
      const Eigen::MatrixXd y_part = yt.real().transpose();
      xb.real() += owner_->a_bd_ * y_part;
    }
    {
      const Eigen::MatrixXd y_part = yt.imag().transpose();
      xb.imag() += owner_->a_bd_ * y_part;
    }
    xb = row_scale_.asDiagonal() * xb;
    xb = s_lu_.solve(xb);
    // x_d = Y + W x_b, transposed: x_d^T = Y^T + x_b^T W^T
    yt.noalias() += xb.transpose() * wt_;
  }
  for (int p = 0; p < nd; ++p) x.row(perm[p]) = yt.col(p).transpose();
  for (int q = 0; q < m; ++q) x.row(perm[nd + q]) = xb.row(q);
}

size_t ShiftedBorderedSchur::memory_bytes() const {
  size_t ints = perm_.size() + block_offset_.size() + lu_offset_.size() + structure_.border.size();
  for (const auto& b : structure_.blocks) ints += b.size();
  return sizeof(*this) + ints * sizeof(int) + block_a_.size() * sizeof(double) +
         static_cast<size_t>(a_db_t_.size() + a_bd_.size() + a_bb_.size()) * sizeof(double);
}

size_t ShiftedBorderedSchur::factor_bytes() const {
  const size_t m = static_cast<size_t>(m_), nd = static_cast<size_t>(nd_);
  return block_a_.size() * sizeof(cd) + nd * sizeof(int) + m * nd * sizeof(cd) +
         m * sizeof(double) + m * m * sizeof(cd) + m * sizeof(int);
}

}  // namespace lvlin
