#include "hilsim/solvers/finite_difference_jacobian.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace hilsim::solvers {
namespace {

constexpr std::size_t kN = 12;

// f_i = x_i^2 + 0.5 x_{i+1} (a band), and the last two states integrals
// that nothing reads (their columns hold only a zero diagonal). With
// `late`, f_0 also depends on x_5: a dependency that shows only later.
struct Banded {
  bool late = false;
  void operator()(std::span<const double> x, std::span<double> f) const {
    for (std::size_t i = 0; i < kN; ++i) f[i] = x[i] * x[i] + (i + 1 < kN - 2 ? 0.5 * x[i + 1] : 0.0);
    f[kN - 2] = x[0];
    f[kN - 1] = x[1];
    if (late) f[0] += 3.0 * x[5];
  }
};

std::vector<models::Port> states() {
  std::vector<models::Port> p(kN);
  for (std::size_t i = 0; i < kN; ++i) p[i] = {"x" + std::to_string(i), "1"};
  return p;
}

// J at x, where f(x) is evaluated first as a solver would.
std::vector<double> at(FiniteDifferenceJacobian& d, std::span<const double> x, const Banded& f) {
  std::vector<double> f0(kN), J(kN * kN);
  f(x, f0);
  d.evaluate(x, f0, J.data(), f);
  return J;
}

TEST(FiniteDifferenceJacobian, GroupedColumnsGiveTheDenseJacobianWithFewerRightHandSides) {
  const auto ports = states();
  FiniteDifferenceJacobian grouped(ports, {true, 2, 0}), dense(ports, {false, 2, 0});
  Banded f;
  std::vector<double> x(kN);
  for (std::size_t i = 0; i < kN; ++i) x[i] = 1.0 + 0.1 * static_cast<double>(i);
  for (int k = 0; k < 2; ++k) at(grouped, x, f);  // learning: dense
  EXPECT_EQ(grouped.rhs_calls(), 2 * kN);
  ASSERT_GT(grouped.groups(), 0u);
  x[3] = 2.5;  // elsewhere than it learned
  const auto J = at(grouped, x, f), want = at(dense, x, f);
  EXPECT_EQ(J, want);  // the same differences, bit for bit
  EXPECT_LE(grouped.groups(), 3u);  // a band of width two, the integrals riding along
  EXPECT_EQ(grouped.rhs_calls(), 2 * kN + grouped.groups());
  EXPECT_EQ(grouped.pattern_growths(), 0);
  // The pattern as CSC: the diagonal always, the band, the integrals' rows.
  const auto begin = grouped.column_begin();
  const auto rows = grouped.rows();
  EXPECT_EQ(begin[kN], rows.size());
  EXPECT_EQ(std::vector<std::uint32_t>(rows.begin() + begin[0], rows.begin() + begin[1]),
            (std::vector<std::uint32_t>{0, kN - 2}));
  EXPECT_EQ(std::vector<std::uint32_t>(rows.begin() + begin[kN - 1], rows.begin() + begin[kN]),
            (std::vector<std::uint32_t>{kN - 1}));
}

TEST(FiniteDifferenceJacobian, ACheckWidensThePatternWithADependencyThatShowsOnlyLater) {
  const auto ports = states();
  FiniteDifferenceJacobian d(ports, {true, 2, 3}), dense(ports, {false, 1, 0});
  Banded f;
  const std::vector<double> x(kN, 1.0);
  for (int k = 0; k < 2; ++k) at(d, x, f);
  f.late = true;
  // Grouped before the check: the new entry is not in the pattern.
  EXPECT_EQ(at(d, x, f)[5 * kN + 0], 0.0);
  at(d, x, f);
  const long version = d.pattern_version();
  const auto checked = at(d, x, f);  // the third after learning: dense
  EXPECT_EQ(d.pattern_growths(), 1);
  EXPECT_GT(d.pattern_version(), version);
  EXPECT_NEAR(checked[5 * kN + 0], 3.0, 1e-6);
  EXPECT_EQ(at(d, x, f), at(dense, x, f));  // grouped again, on the wider pattern
}

}  // namespace
}  // namespace hilsim::solvers
