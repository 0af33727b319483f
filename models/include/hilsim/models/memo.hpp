// The last value of a pure function of a component's state (and inputs),
// kept with its arguments. A component's outputs and its derivatives are
// asked for at the same point one after the other (a Diagram evaluates a
// part's outputs for its neighbours before its inputs are known; a solver
// evaluates the event indicators at the end of a step, then its next
// stage's derivatives there), and both need the same flows: with a memo
// they are computed once. The arguments are compared by value, so a caller
// that reuses a buffer for another point gets a fresh evaluation; a NaN
// never compares equal, so a broken state is evaluated every time.
//
// A subsystem is evaluated by one thread at a time (a Diagram's scratch is
// kept the same way), so the memo needs no lock.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>

namespace hilsim::models {

template <typename Value, std::size_t N>
class Memo {
 public:
  // compute() at (a, b), or the value kept from the last call at the same
  // (a, b); a.size() + b.size() must be N.
  template <typename Compute>
  const Value& get(std::span<const double> a, std::span<const double> b, Compute&& compute) {
    const auto mid = key_.begin() + static_cast<std::ptrdiff_t>(a.size());
    if (!valid_ || !std::equal(a.begin(), a.end(), key_.begin()) || !std::equal(b.begin(), b.end(), mid)) {
      value_ = compute();
      std::copy(b.begin(), b.end(), std::copy(a.begin(), a.end(), key_.begin()));
      valid_ = true;
    }
    return value_;
  }

 private:
  std::array<double, N> key_{};
  Value value_{};
  bool valid_ = false;
};

}  // namespace hilsim::models
