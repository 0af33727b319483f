// One instance of an exported part (exported_part.hpp) behind the FMI
// model-exchange state machine, written once for both versions: the FMI 2
// and FMI 3 functions (fmi2_functions.cpp, fmi3_functions.cpp) only
// translate arguments and statuses. Every call names its FMI function for
// the messages; a call in the wrong mode, an unknown value reference or a
// variable that cannot be set is Error, logged through the importer's
// callback (category logStatusError), and leaves the instance as it was.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hilsim/fmu_export/exported_part.hpp"
#include "hilsim/fmu_export/package.hpp"

namespace hilsim::fmu_export {

enum Status : int { ok = 0, warning = 1, discard = 2, error = 3, fatal = 4 };

class ExportedInstance {
 public:
  enum class Mode { instantiated, initialization, event, continuous, terminated };
  // status, category, message: the version's logger callback.
  using Logger = std::function<void(int, const char*, const std::string&)>;

  // Reads <resources>/hilsim_part.txt and builds the part; throws
  // std::exception (ExportError, models::ParameterError, ...) for a
  // resource it cannot use or a token that is not the FMU's. The FMI
  // version decides the few calls whose modes differ between 2 and 3.
  ExportedInstance(int fmi_version, const std::string& resources, const std::string& token, Logger logger);

  void set_debug_logging(bool on, const std::vector<std::string>& categories);

  // The start time (FMI 2's setupExperiment, FMI 3's enterInitializationMode).
  Status setup_experiment(const char* fn, double start_time_s);
  Status enter_initialization_mode(const char* fn);
  Status exit_initialization_mode(const char* fn);
  Status enter_event_mode(const char* fn);
  Status update_discrete_states(const char* fn, bool& again, bool& terminate, bool& states_changed,
                                bool& next_time_defined, double& next_time_s);
  Status enter_continuous_time_mode(const char* fn);
  Status completed_integrator_step(const char* fn, bool& enter_event_mode, bool& terminate);
  Status terminate(const char* fn);
  Status reset(const char* fn);

  Status set_time(const char* fn, double t_s);
  Status set_continuous_states(const char* fn, const double* x, std::size_t n);
  Status get_continuous_states(const char* fn, double* x, std::size_t n);
  Status get_nominals(const char* fn, double* nominals, std::size_t n);
  Status get_derivatives(const char* fn, double* dx, std::size_t n);
  Status get_event_indicators(const char* fn, double* g, std::size_t n);
  Status get_real(const char* fn, const std::uint32_t* vr, std::size_t n, double* values);
  Status set_real(const char* fn, const std::uint32_t* vr, std::size_t n, const double* values);
  // Types the part has no variables of: OK for none, else Error.
  Status no_variables(const char* fn, std::size_t n);
  Status unsupported(const char* fn);

  std::size_t num_states() const { return x_.size(); }
  std::size_t num_event_indicators() const { return g_.size(); }

 private:
  bool in(const char* fn, std::initializer_list<Mode> modes);
  Status fail(const char* fn, const std::string& why);
  void rebuild();                 // the part from the parameters as set
  void start();                   // initial state and inputs of the part as built
  void invalidate() { y_ok_ = dx_ok_ = g_ok_ = false; }
  Status checked(const char* fn);  // Error when the part's own calls failed (Subsystem::failure)
  const std::vector<double>& outputs();
  const std::vector<double>& derivatives();
  const std::vector<double>& indicators();
  static signed char side_of(double g) { return g >= 0.0 ? 1 : -1; }

  PartResource resource_;
  std::unique_ptr<ExportedPart> part_;
  Logger logger_;
  bool log_events_ = false;
  int fmi_version_;
  Mode mode_ = Mode::instantiated;
  std::vector<double> parameters_;  // as set, by parameter index
  bool rebuild_needed_ = false;
  double t_ = 0.0, start_time_s_ = 0.0;
  std::vector<double> x_, u_, y_, dx_, g_, x_before_;
  bool y_ok_ = false, dx_ok_ = false, g_ok_ = false;
  // Which side of zero each indicator was on where the importer last
  // accepted a step or handled an event, to tell at the next event which
  // indicators crossed (FMI hands the FMU no such list). Before the step
  // just completed, too: an importer may announce the step that ends at a
  // crossing before it enters event mode there (FMI's own algorithm does).
  // Zero counts as positive, as in hilsim's own solvers, so that an
  // exported part run by hilsim sees the events the built-in one does; a
  // crossing its importer did not stop at (an indicator that reached 0
  // exactly) is asked for as a step event at the next completed step.
  std::vector<signed char> side_, side_before_;
  bool sides_known_ = false;
  static constexpr double kNever = std::numeric_limits<double>::quiet_NaN();  // equal to no time
  double t_completed_ = kNever, t_event_ = kNever;
  bool step_event_ = false;  // the part asked for one at the last completed step
  std::vector<models::Crossing> crossed_;
};

}  // namespace hilsim::fmu_export
