// df/dx of a subsystem by forward differences, for the implicit methods
// (CVODE BDF's Newton iteration, the linearly implicit Euler step).
//
// Dense, one right-hand side per state. Grouped (Curtis, Powell and Reid,
// "On the estimation of sparse Jacobian matrices", 1974): columns that
// share no row are perturbed together, one right-hand side per group, and
// a column no other row depends on (an integral that only feeds an
// output, a sampled value) rides along in the first group. The pattern is not declared by
// the components; it is learned: the first `learn` evaluations are dense
// and record every entry that was not exactly zero, and every
// `check_every`-th evaluation after them is dense again and widens the
// pattern with what it finds (counted: a dependency that shows only in
// some phases of the cycle, a valve that was closed while it learned).
//
// All storage is sized at construction: evaluating, learning and
// regrouping never allocate (they run in a partition's step).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "hilsim/models/subsystem.hpp"

namespace hilsim::solvers {

struct JacobianSettings {
  bool grouped = true;
  long learn = 32;        // dense evaluations before grouping
  long check_every = 16;  // then every N-th evaluation dense, to widen the pattern
};

class FiniteDifferenceJacobian {
 public:
  FiniteDifferenceJacobian(std::span<const models::Port> states, JacobianSettings settings);

  // J (column-major, n x n, leading dimension n) at x, where f = f(x) and
  // rhs(x_perturbed, f_out) evaluates the right-hand side elsewhere.
  template <typename Rhs>
  void evaluate(std::span<const double> x, std::span<const double> f, double* J, Rhs&& rhs) {
    const bool dense = !settings_.grouped || evaluations_ < settings_.learn ||
                       (settings_.check_every > 0 && (evaluations_ - settings_.learn) % settings_.check_every ==
                                                         settings_.check_every - 1);
    ++evaluations_;
    std::copy(x.begin(), x.end(), x_plus_.begin());
    if (dense) {
      bool grew = false;
      for (std::size_t j = 0; j < n_; ++j) {
        const double dx = perturb(j);
        rhs(std::span<const double>(x_plus_), std::span<double>(f_plus_));
        x_plus_[j] = x[j];
        for (std::size_t i = 0; i < n_; ++i) {
          const double d = f_plus_[i] - f[i];
          J[j * n_ + i] = d / dx;
          if (d != 0.0 && !pattern_[j * n_ + i]) {
            pattern_[j * n_ + i] = 1;
            grew = true;
          }
        }
      }
      rhs_calls_ += n_;
      if (grew) {
        if (grouped_ready_) ++pattern_growths_;
        rebuild_columns();
      }
      if (settings_.grouped && ((!grouped_ready_ && evaluations_ >= settings_.learn) || (grouped_ready_ && grew)))
        regroup();
      return;
    }
    std::fill(J, J + n_ * n_, 0.0);
    for (std::size_t g = 0; g < groups_; ++g) {
      for (std::uint32_t c = group_begin_[g]; c < group_begin_[g + 1]; ++c) dx_[group_columns_[c]] = perturb(group_columns_[c]);
      rhs(std::span<const double>(x_plus_), std::span<double>(f_plus_));
      for (std::uint32_t c = group_begin_[g]; c < group_begin_[g + 1]; ++c) {
        const std::uint32_t j = group_columns_[c];
        x_plus_[j] = x[j];
        for (std::uint32_t r = row_begin_[j]; r < row_begin_[j + 1]; ++r)
          J[j * n_ + rows_[r]] = (f_plus_[rows_[r]] - f[rows_[r]]) / dx_[j];
      }
    }
    rhs_calls_ += groups_;
  }

  std::uint64_t rhs_calls() const { return rhs_calls_; }
  long pattern_growths() const { return pattern_growths_; }
  // 0 until the pattern is learned (every evaluation dense so far).
  std::size_t groups() const { return grouped_ready_ ? groups_ : 0; }
  // The pattern by column (compressed sparse column): column j's rows are
  // rows()[column_begin()[j] .. column_begin()[j + 1]), ascending; the
  // diagonal is always in it (a sparse linear solver forms I - gamma J in
  // place). It changes only where pattern_version() does.
  std::span<const std::uint32_t> column_begin() const { return row_begin_; }
  std::span<const std::uint32_t> rows() const { return {rows_.data(), row_begin_[n_]}; }
  long pattern_version() const { return pattern_version_; }

 private:
  // Moves x_plus_[j] by an increment scaled by the state's size, never
  // below its nominal's; returns the increment as represented.
  double perturb(std::size_t j) {
    const double saved = x_plus_[j];
    x_plus_[j] = saved + sqrt_eps_ * std::max(std::abs(saved), nominal_[j]);
    return x_plus_[j] - saved;
  }
  // Rows per column from the pattern.
  void rebuild_columns();
  // Columns into groups (greedy, in column order: each into the first
  // group none of whose rows it has).
  void regroup();

  std::size_t n_;
  JacobianSettings settings_;
  const double sqrt_eps_ = std::sqrt(std::numeric_limits<double>::epsilon());
  std::vector<double> nominal_, x_plus_, f_plus_, dx_;
  std::vector<unsigned char> pattern_;       // n x n, column-major: J(i, j) seen non-zero
  std::vector<unsigned char> group_rows_;    // scratch of regroup(): n groups x n rows taken
  std::vector<std::uint32_t> rows_, row_begin_;              // the pattern by column (CSC)
  std::vector<std::uint32_t> group_columns_, group_begin_;   // the columns by group
  std::vector<std::uint32_t> group_of_, next_slot_;          // scratch of regroup()
  std::size_t groups_ = 0;
  bool grouped_ready_ = false;
  long evaluations_ = 0, pattern_growths_ = 0, pattern_version_ = 0;
  std::uint64_t rhs_calls_ = 0;
};

}  // namespace hilsim::solvers
