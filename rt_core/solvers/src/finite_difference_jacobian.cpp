#include "hilsim/solvers/finite_difference_jacobian.hpp"

#include <numeric>

namespace hilsim::solvers {

FiniteDifferenceJacobian::FiniteDifferenceJacobian(std::span<const models::Port> states, JacobianSettings settings)
    : n_(states.size()),
      settings_(settings),
      nominal_(n_),
      x_plus_(n_),
      f_plus_(n_),
      dx_(n_),
      pattern_(n_ * n_, 0),
      group_rows_(settings.grouped ? n_ * n_ : 0, 0),
      rows_(n_ * n_),
      row_begin_(n_ + 1, 0),
      group_columns_(n_),
      group_begin_(n_ + 1, 0),
      group_of_(n_),
      next_slot_(n_) {
  for (std::size_t j = 0; j < n_; ++j) {
    nominal_[j] = states[j].nominal;
    pattern_[j * n_ + j] = 1;
  }
  rebuild_columns();
}

void FiniteDifferenceJacobian::rebuild_columns() {
  std::uint32_t r = 0;
  for (std::size_t j = 0; j < n_; ++j) {
    row_begin_[j] = r;
    for (std::size_t i = 0; i < n_; ++i)
      if (pattern_[j * n_ + i]) rows_[r++] = static_cast<std::uint32_t>(i);
  }
  row_begin_[n_] = r;
  ++pattern_version_;
}

void FiniteDifferenceJacobian::regroup() {
  std::fill(group_rows_.begin(), group_rows_.end(), 0);
  std::fill(group_begin_.begin(), group_begin_.end(), 0);
  groups_ = 0;
  for (std::size_t j = 0; j < n_; ++j) {
    std::size_t g = 0;
    auto fits = [&](std::size_t group) {
      const unsigned char* taken = &group_rows_[group * n_];
      for (std::uint32_t k = row_begin_[j]; k < row_begin_[j + 1]; ++k)
        if (taken[rows_[k]]) return false;
      return true;
    };
    while (!fits(g)) ++g;
    unsigned char* taken = &group_rows_[g * n_];
    for (std::uint32_t k = row_begin_[j]; k < row_begin_[j + 1]; ++k) taken[rows_[k]] = 1;
    group_of_[j] = static_cast<std::uint32_t>(g);
    ++group_begin_[g + 1];
    groups_ = std::max(groups_, g + 1);
  }
  std::partial_sum(group_begin_.begin(), group_begin_.end(), group_begin_.begin());
  std::copy(group_begin_.begin(), group_begin_.end() - 1, next_slot_.begin());
  for (std::size_t j = 0; j < n_; ++j) group_columns_[next_slot_[group_of_[j]]++] = static_cast<std::uint32_t>(j);
  grouped_ready_ = true;
}

}  // namespace hilsim::solvers
