#include "hilsim/models/diagram.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "hilsim/models/first_order_lag.hpp"

namespace hilsim::models {
namespace {

// y = k*u: a component with direct feedthrough, to test ordering.
class Gain final : public Subsystem {
 public:
  Gain(std::string name, double k) : name_(std::move(name)), k_(k) {}
  std::string_view name() const override { return name_; }
  std::span<const Port> states() const override { return {}; }
  std::span<const Port> inputs() const override { return in_; }
  std::span<const Port> outputs() const override { return out_; }
  bool has_direct_feedthrough() const override { return true; }
  void initial_state(std::span<double>) const override {}
  void derivatives(double, std::span<const double>, std::span<const double>, std::span<double>) const override {}
  void outputs(double, std::span<const double>, std::span<const double> u, std::span<double> y) const override {
    y[0] = k_ * u[0];
  }

 private:
  std::string name_;
  double k_;
  std::array<Port, 1> in_{Port{"u", "1"}}, out_{Port{"y", "1"}};
};

TEST(Diagram, QualifiesPortsAndExposesUnfedInputs) {
  auto a = std::make_shared<FirstOrderLag>("a", 0.5, 0.0);
  auto b = std::make_shared<FirstOrderLag>("b", 0.5, 0.0);
  Diagram d("d", {a, b}, {Wire{0, 0, 1, 0}});
  ASSERT_EQ(d.num_inputs(), 1u);
  EXPECT_EQ(d.inputs()[0].name, "a.u");
  ASSERT_EQ(d.num_outputs(), 2u);
  EXPECT_EQ(d.outputs()[1].name, "b.y");
  EXPECT_EQ(d.num_states(), 2u);
  EXPECT_FALSE(d.has_direct_feedthrough());
}

TEST(Diagram, DerivativesUseInternalSignals) {
  auto a = std::make_shared<FirstOrderLag>("a", 0.5, 0.0);
  auto b = std::make_shared<FirstOrderLag>("b", 0.25, 0.0);
  Diagram d("d", {a, b}, {Wire{0, 0, 1, 0}});
  std::vector<double> x{0.4, 0.1}, u{1.0}, dx(2);
  d.derivatives(0.0, x, u, dx);
  EXPECT_DOUBLE_EQ(dx[0], (1.0 - 0.4) / 0.5);
  EXPECT_DOUBLE_EQ(dx[1], (0.4 - 0.1) / 0.25);
}

TEST(Diagram, OrdersFeedthroughPartsAfterTheirSources) {
  // Listed in the wrong order on purpose: g2 reads g1, which reads the lag.
  auto lag = std::make_shared<FirstOrderLag>("lag", 1.0, 2.0);
  auto g2 = std::make_shared<Gain>("g2", 10.0);
  auto g1 = std::make_shared<Gain>("g1", 3.0);
  Diagram d("d", {g2, g1, lag}, {Wire{2, 0, 1, 0}, Wire{1, 0, 0, 0}});
  ASSERT_EQ(d.num_inputs(), 1u);  // lag.u
  std::vector<double> x(1), u{0.0}, y(3);
  d.initial_state(x);
  d.outputs(0.0, x, u, y);
  EXPECT_DOUBLE_EQ(y[0], 60.0);  // g2.y = 10 * 3 * 2
  EXPECT_DOUBLE_EQ(y[1], 6.0);
}

TEST(Diagram, RejectsAlgebraicLoop) {
  auto g1 = std::make_shared<Gain>("g1", 1.0);
  auto g2 = std::make_shared<Gain>("g2", 1.0);
  EXPECT_THROW(Diagram("d", {g1, g2}, {Wire{0, 0, 1, 0}, Wire{1, 0, 0, 0}}), std::invalid_argument);
}

TEST(Diagram, RejectsInputFedTwice) {
  auto a = std::make_shared<FirstOrderLag>("a", 1.0, 0.0);
  auto b = std::make_shared<FirstOrderLag>("b", 1.0, 0.0);
  EXPECT_THROW(Diagram("d", {a, b}, {Wire{0, 0, 1, 0}, Wire{1, 0, 1, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace hilsim::models

namespace hilsim::models {
namespace {

// Counts outputs() calls, to check that derivatives() evaluates only the
// outputs some wire needs.
class CountingLag final : public Subsystem {
 public:
  explicit CountingLag(std::string name) : name_(std::move(name)) {}
  std::string_view name() const override { return name_; }
  std::span<const Port> states() const override { return x_; }
  std::span<const Port> inputs() const override { return in_; }
  std::span<const Port> outputs() const override { return out_; }
  bool has_direct_feedthrough() const override { return false; }
  void initial_state(std::span<double> x) const override { x[0] = 0; }
  void derivatives(double, std::span<const double> x, std::span<const double> u, std::span<double> dx) const override {
    dx[0] = u[0] - x[0];
  }
  void outputs(double, std::span<const double> x, std::span<const double>, std::span<double> y) const override {
    ++calls;
    y[0] = x[0];
  }
  mutable int calls = 0;

 private:
  std::string name_;
  std::array<Port, 1> x_{Port{"x", "1"}}, in_{Port{"u", "1"}}, out_{Port{"y", "1"}};
};

TEST(Diagram, DerivativesEvaluateOnlyWiredOutputs) {
  auto a = std::make_shared<CountingLag>("a");
  auto b = std::make_shared<CountingLag>("b");
  Diagram d("d", {a, b}, {Wire{0, 0, 1, 0}});
  std::vector<double> x{0.5, 0.0}, u{1.0}, dx(2);
  d.derivatives(0.0, x, u, dx);
  EXPECT_EQ(a->calls, 1);
  EXPECT_EQ(b->calls, 0);
  EXPECT_DOUBLE_EQ(dx[1], 0.5);
}

}  // namespace
}  // namespace hilsim::models
