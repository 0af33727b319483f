// The co-simulation algorithm: who reads which output of whom, and when.
// It never sees the wall clock; the Executive paces it.
//
// In communication step k a partition (1) gathers its inputs u_k, (2)
// publishes y_k = G(x_k, u_k), (3) integrates x_k -> x_{k+1} with u_k held.
//   strict  (Gauss-Seidel): an input whose producer comes earlier in the
//           order reads the producer's y_k (same step); one from a later
//           producer reads y_{k-1}. Partitions run in order.
//   relaxed (Jacobi): every input reads y_{k-1} (the paper's
//           U2(t) = Y1(t - h)), so all partitions can run in parallel.
// A link marked `average` carries the integral of a rate; the consumer
// receives (Y_j - Y_{j-1}) / h for the sample Y_j it reads, so everything
// the producer sends arrives, one step late under relaxed coupling.
// Under the first-order hold (InputHold::first) an input from another
// partition is not held constant over the step but follows a line with the
// slope of its last two samples, (v_k - v_{k-1}) / h. A value's line passes
// through v_k at the instant it was taken (t_{k-1} for a relaxed y_{k-1}),
// so the relaxed delay is extrapolated away to first order. A mean rate's
// line is centred on the step that uses it, so the step still receives
// exactly the mean rate it read (everything sent arrives, as under the
// zero-order hold): extrapolating the engine's pulsating flows 2.5 steps
// ahead diverged at 500 us. Either line meets the next one within a second
// difference of the signal, where the zero-order hold jumps by a first
// difference, so a variable-step solver need not restart at each boundary
// (see solver.input_restart_threshold). External inputs (a scenario, CAN)
// are always held: they change when a manipulator sets them; so are
// outputs that change only at events (Port::held: a cycle's result, an
// FMU's discrete variable), whose steps a line would overshoot.
// Outputs live in per-partition double buffers indexed by k mod 2, so the
// result depends only on k, never on thread timing. Partitions may step on
// different threads: step() waits (spinning, lock-free) until its inputs
// are published and until its consumers have read the slot it overwrites.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hilsim/models/assembly.hpp"
#include "hilsim/solvers/integrator.hpp"

namespace hilsim::executive {

enum class Coupling { strict, relaxed };
// The name used in configs and reports: "strict", "relaxed".
const char* to_string(Coupling coupling);
// How an exchanged signal is held over a communication step (see above).
enum class InputHold { zero, first };
// "zero", "first".
const char* to_string(InputHold hold);

struct PartitionSetup {
  std::string name;
  solvers::SolverSettings solver;
};

// A value for an external input, by qualified name ("lag1.u").
struct InputValue {
  std::string name;
  double value = 0.0;
};

// What a partition needs to go on from where a run stopped, as the step
// after its last would have (saved by a run, restored into a new one): its
// state, the integrals its averaged inputs last read, its outputs of the
// last step (what the next step's relaxed inputs read), its solver's view
// of its event indicators, and the inputs' last samples (the first-order
// hold's line starts from them; empty: the first step's line is flat). A
// fixed-step solver then continues bit for bit; CVODE restarts there (its
// history is not handed on).
struct PartitionState {
  std::string name;
  std::vector<double> x, last_integrals, y_last_step;
  std::vector<int> indicator_sides;
  std::vector<double> input_samples;
};

// A value a step made NaN or infinite: an output of y_k, or a state of
// x_{k+1} (a derivative that is not finite leaves its state so), by index.
struct NonFinite {
  enum class Kind { none, output, state } kind = Kind::none;
  std::size_t index = 0;
  double value = 0.0;
};

// What one step() did: gave up waiting for another partition (nothing was
// stepped), or stepped with the solver's result. A diverged step is a
// failed one: solver.ok false, and non_finite names the value.
struct StepOutcome {
  bool aborted = false;
  solvers::StepResult solver;
  NonFinite non_finite;
};

class CoupledSystem {
 public:
  // `order` lists every partition once: the strict order, and the order one
  // worker runs them in. `inputs` must give every external input a value
  // but those whose port has a start (a fault input: healthy unless driven).
  // Throws std::invalid_argument naming what is wrong.
  CoupledSystem(models::Assembly assembly, std::vector<PartitionSetup> order,
                Coupling coupling, double communication_step_s,
                const std::vector<InputValue>& inputs, InputHold hold = InputHold::zero);

  std::size_t num_partitions() const { return parts_.size(); }
  const std::string& partition_name(std::size_t i) const { return parts_[i].name; }
  const models::Subsystem& partition_system(std::size_t i) const { return *parts_[i].system; }
  const solvers::SolverStats& solver_stats(std::size_t i) const { return parts_[i].integrator->stats(); }
  Coupling coupling() const { return coupling_; }
  double communication_step_s() const { return h_s_; }

  // Step k of partition i (in this object's order): gather, publish,
  // integrate. Each partition steps k = 0, 1, 2, ... on one thread; threads
  // may run different partitions concurrently. On one thread, run the
  // partitions of a step in order. Returns `aborted`, without stepping,
  // when `abort` is set while it waits for another partition.
  StepOutcome step(std::size_t i, std::int64_t k, const std::atomic<bool>* abort = nullptr);
  // The first half of step(): gathers the inputs of step k and publishes
  // y_k, without integrating. After a run of N steps, publishing N (every
  // partition, in order) gives the outputs at the run's end time t_N.
  // Returns false when `abort` is set while it waits.
  bool publish(std::size_t i, std::int64_t k, const std::atomic<bool>* abort = nullptr);
  // publish() of the end time after a run: y_N without taking the step's
  // integrals, so that state_after() can still hand the run on.
  void publish_end(std::size_t i, std::int64_t k);

  // After a run of N steps ended cleanly (publish_end done): each
  // partition's continuation. restore() puts one into a system not yet
  // stepped, so that its step 0 is the saved run's step N: the models see
  // the time go on from t_N (so that a continuation is bit for bit the run
  // it continues), while the run's own clock (its files, frames and log)
  // restarts at 0. A state saved at another communication step is a warm
  // start, not an exact continuation: its end must be a whole number of this
  // run's steps, and the averaged inputs' first mean rate is the saved run's
  // last. Throws std::invalid_argument naming a partition that differs in
  // name or size, or an end that is not a whole number of steps.
  std::vector<PartitionState> state_after(std::int64_t steps_done) const;
  std::int64_t first_step() const { return first_step_; }
  void restore(const std::vector<PartitionState>& states, std::int64_t saved_steps, double saved_step_s);

  // Blocks until every partition has published y_k (or `abort` is set).
  bool wait_all_published(std::int64_t k, const std::atomic<bool>* abort) const;
  // The last step whose outputs every partition has published.
  std::int64_t published_step() const;

  // y_k of partition i, valid after step(i, k) until step(i, k + 2).
  std::span<const double> outputs(std::size_t i, std::int64_t k) const;
  std::span<const double> state(std::size_t i) const { return parts_[i].x; }
  // The inputs partition i used at the start of its last step, and their
  // rates over it (zero but under the first-order hold).
  std::span<const double> inputs(std::size_t i) const { return parts_[i].u; }
  std::span<const double> input_rates(std::size_t i) const { return parts_[i].du; }

  // Overwrites an external input from now on (a manipulator: scenario,
  // CAN). Any thread may call it while partitions step; a partition reads
  // the value when it next gathers its inputs.
  void set_input(std::size_t external_index, double value);
  double input_value(std::size_t external_index) const;
  const std::vector<models::ExternalInput>& externals() const { return externals_; }

 private:
  struct Source {
    enum Kind : std::uint8_t { external, same_step, previous_step } kind;
    std::size_t partition;  // producer (links) or external index
    std::size_t index;      // producer output
    bool average = false;   // the output is an integral: pass its mean rate
    bool line = false;      // first-order hold (never external inputs, nor outputs that are Port::held)
    // Where the line is at t_k: v_k + lead_steps (v_k - v_{k-1}); a relaxed
    // value 1, a same-step one 0, a mean rate -1/2.
    double lead_steps = 0.0;
  };
  struct Part {
    std::string name;
    std::shared_ptr<const models::Subsystem> system;
    std::unique_ptr<solvers::Integrator> integrator;
    std::vector<Source> sources;  // one per input
    // The producers to wait for before gathering, each once, with the step
    // it must have published: k (same_step) or k - 1.
    std::vector<std::pair<std::size_t, int>> producers;
    std::vector<double> x, u, du;  // the inputs at t_k and their rates over the step
    std::vector<double> last;     // per input: the integral read last step
    std::vector<double> sample;   // per input: the value (or mean rate) read last step
    bool sampled = false;         // `sample` holds the last step's (not after a warm start)
    std::vector<double> y[2];     // y[k & 1]
  };
  // Reads the inputs of step k; `k < 0` (initialisation) only samples the
  // integrals and gives averaged inputs a zero rate. `take` false leaves
  // the integrals read last step as they are.
  void gather(Part& p, std::int64_t k, bool take = true);
  bool publish(std::size_t i, std::int64_t k, const std::atomic<bool>* abort, bool take);

  std::vector<Part> parts_;
  std::vector<std::vector<std::size_t>> consumers_;  // per producer
  // Last step each partition has published its outputs for / gathered its
  // inputs for; written by its own thread, read by the others. One cache
  // line each: a worker's store must not take the line another is polling
  // for its own producer (false sharing).
  struct alignas(64) StepCounter {
    std::atomic<std::int64_t> step{-1};
  };
  std::vector<StepCounter> published_, gathered_;
  std::vector<models::ExternalInput> externals_;
  std::vector<std::atomic<double>> external_values_;
  Coupling coupling_;
  InputHold hold_;
  double h_s_;
  std::int64_t first_step_ = 0;  // the models' step number of step 0 (a continued run's)
  double model_time(std::int64_t k) const { return static_cast<double>(k + first_step_) * h_s_; }
};

}  // namespace hilsim::executive
