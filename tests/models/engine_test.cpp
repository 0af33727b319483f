// The engine model against physics and the reference table of
// docs/engine-model.md. Each operating point is a run config in configs/;
// the test cell closes the fuel loop where lambda 1 is expected.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include "engine_test_cell.hpp"
#include "hilsim/models/engine/cylinder.hpp"
#include "hilsim/models/engine/engine_model.hpp"

namespace hilsim::testing {
namespace {

const char* kPartLoad = "configs/engine_2500rpm.yaml";
const char* kFullLoad = "configs/engine_full_load_3000rpm.yaml";

TEST(EngineModel, ReportsTensOfStatesAndIndicatorsAndThePaperPartitions) {
  EngineTestCell mono({.config = kPartLoad, .monolithic = true});
  const auto& m = mono.system().partition_system(0);
  EXPECT_GE(m.num_states(), 80u);
  EXPECT_GE(m.num_event_indicators(), 30u);
  EngineTestCell part({.config = kPartLoad});
  std::vector<std::string> names;
  for (std::size_t i = 0; i < part.system().num_partitions(); ++i) names.push_back(part.system().partition_name(i));
  EXPECT_EQ(names, (std::vector<std::string>{"airpath", "cyl1", "cyl2", "cyl3", "cyl4"}));
  std::size_t states = 0;
  for (std::size_t i = 0; i < part.system().num_partitions(); ++i)
    states += part.system().partition_system(i).num_states();
  EXPECT_EQ(states, m.num_states());
}

// The gas the cylinders have sent through their valves and the airpath has
// not (yet) absorbed: zero in one partition; under the exchange of
// integrated flows, the flow of the last step or two.
double mass_in_transit_kg(const EngineTestCell& cell) {
  double sent_iv = 0.0, sent_ev = 0.0;
  for (int c = 1; c <= 4; ++c) {
    sent_iv += cell.value("cyl" + std::to_string(c) + ".m_iv");
    sent_ev += cell.value("cyl" + std::to_string(c) + ".m_ev");
  }
  return std::abs(sent_iv - cell.value("airpath.m_iv_absorbed")) +
         std::abs(sent_ev - cell.value("airpath.m_ev_absorbed"));
}

// All gas in the engine, less what came in from ambient and the injectors,
// plus what left to ambient, and the exchange still in transit between
// partitions (sent by a cylinder, not yet absorbed by the airpath).
double mass_balance_kg(const EngineTestCell& cell) {
  double b = cell.value("airpath.m_total") - cell.value("airpath.m_from_ambient") +
             cell.value("airpath.m_to_ambient");
  double sent_iv = 0.0, sent_ev = 0.0;
  for (int c = 1; c <= 4; ++c) {
    const std::string cyl = "cyl" + std::to_string(c);
    b += cell.value(cyl + ".m_total") - cell.value(cyl + ".m_injected");
    sent_iv += cell.value(cyl + ".m_iv");
    sent_ev += cell.value(cyl + ".m_ev");
  }
  return b - (sent_iv - cell.value("airpath.m_iv_absorbed")) + (sent_ev - cell.value("airpath.m_ev_absorbed"));
}

class MassConservation : public ::testing::TestWithParam<bool> {};

TEST_P(MassConservation, OverAFullCycleToRoundOff) {
  const bool monolithic = GetParam();
  EngineTestCell cell({.config = kPartLoad, .monolithic = monolithic, .lambda_target = 1.0});
  cell.run(0.2);
  const double before = mass_balance_kg(cell);
  double throughput = -cell.value("airpath.m_from_ambient");
  double most_in_transit = 0.0;
  cell.run(0.048, [&] { most_in_transit = std::max(most_in_transit, mass_in_transit_kg(cell)); });  // one cycle
  throughput += cell.value("airpath.m_from_ambient");
  const double after = mass_balance_kg(cell);
  EXPECT_GT(throughput, 3e-4);  // the engine breathes: ~0.5 g per cycle here
  // Round-off only: 1e-9 of what flowed through in that cycle.
  EXPECT_NEAR(after, before, 1e-9 * throughput) << "throughput " << throughput << " kg";
  // What the cylinders send is what the airpath absorbs: at once in one
  // partition, within two 50 us steps of valve flow across partitions
  // (a cycle is 960 steps; peak flows are a few times the mean).
  if (monolithic) {
    EXPECT_LT(most_in_transit, 1e-9 * throughput);
  } else {
    EXPECT_LT(most_in_transit, 0.02 * throughput);
  }
  std::printf("%s: most mass in transit %.3g kg, %.3g of the cycle's throughput\n",
              monolithic ? "monolithic" : "partitioned", most_in_transit, most_in_transit / throughput);
}
INSTANTIATE_TEST_SUITE_P(Layouts, MassConservation, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "monolithic" : "partitioned"; });

TEST(EngineModel, MotoredCompressionIsPolytropicWithNBetween130And135) {
  EngineTestCell cell({.config = kPartLoad, .monolithic = true});
  for (int c = 1; c <= 4; ++c) cell.set_input("cyl" + std::to_string(c) + ".fuel_mass", 0.0);
  cell.run(0.5);  // burned gas washes out
  // log p against log V on cylinder 1's compression stroke, IVC+30 to 30 BTDC.
  std::vector<double> lp, lv;
  cell.run(0.05, [&] {
    const double th = cell.value("cyl1.theta_deg");
    if (th > 620.0 && th < 690.0) {
      lp.push_back(std::log(cell.value("cyl1.p")));
      lv.push_back(std::log(cell.value("cyl1.V")));
    }
  });
  ASSERT_GT(lp.size(), 50u);
  const double n = static_cast<double>(lp.size());
  const double mx = std::accumulate(lv.begin(), lv.end(), 0.0) / n, my = std::accumulate(lp.begin(), lp.end(), 0.0) / n;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < lp.size(); ++i) sxy += (lv[i] - mx) * (lp[i] - my), sxx += (lv[i] - mx) * (lv[i] - mx);
  const double polytropic_n = -sxy / sxx;
  std::printf("motored compression, cylinder 1, 620-690 CAD: n = %.4f\n", polytropic_n);
  EXPECT_GE(polytropic_n, 1.30);
  EXPECT_LE(polytropic_n, 1.35);
}

// The plant's fault inputs (README, Failure testing), each against a
// healthy twin run: a misfiring cylinder burns nothing and does no gross
// work, a clogged injector delivers its share of the commanded fuel, a
// boost leak moves gas between the charge-air cooler and ambient the way
// the pressure difference says, and mass is conserved through all three.
TEST(EngineModel, ThePlantsFaultInputsMisfireCloggedInjectorAndBoostLeakActAsTheirPhysicsSays) {
  EngineTestCell healthy({.config = kPartLoad, .monolithic = true});
  EngineTestCell faulty({.config = kPartLoad, .monolithic = true});
  healthy.run(0.2);
  faulty.run(0.2);
  faulty.set_input("cyl2.misfire", 1.0);
  faulty.set_input("cyl3.injector_flow_fraction", 0.5);
  faulty.set_input("airpath.boost_leak_area", 1e-4);  // a 11 mm hole
  auto injected = [](const EngineTestCell& c, int cyl) { return c.value("cyl" + std::to_string(cyl) + ".m_injected"); };
  const double inj3 = injected(faulty, 3), inj4 = injected(faulty, 4);
  const double healthy_out = healthy.value("airpath.m_to_ambient"), faulty_out = faulty.value("airpath.m_to_ambient");
  const double before = mass_balance_kg(faulty), throughput0 = faulty.value("airpath.m_from_ambient");
  const double dp_leak = faulty.value("airpath.p_boost") - 101325.0;  // engine.yaml ambient.p_Pa
  healthy.run(0.096);
  faulty.run(0.096);  // two cycles: each cylinder's stroke sampled at BDC after a whole faulty one
  EXPECT_LT(faulty.value("cyl2.imep_gross"), 0.2 * healthy.value("cyl2.imep_gross"));
  EXPECT_GT(healthy.value("cyl2.imep_gross"), 3e5);
  EXPECT_NEAR(faulty.value("cyl1.imep_gross"), healthy.value("cyl1.imep_gross"), 0.1 * healthy.value("cyl1.imep_gross"));
  EXPECT_NEAR((injected(faulty, 3) - inj3) / (injected(faulty, 4) - inj4), 0.5, 1e-3);
  const double leaked = (faulty.value("airpath.m_to_ambient") - faulty_out) - (healthy.value("airpath.m_to_ambient") - healthy_out);
  std::printf("boost leak at %.0f Pa across it: %.3g kg in two cycles\n", dp_leak, leaked);
  EXPECT_GT(std::abs(leaked), 1e-6);
  EXPECT_EQ(leaked > 0.0, dp_leak > 0.0);  // out above ambient, in below
  const double throughput = faulty.value("airpath.m_from_ambient") - throughput0;
  EXPECT_NEAR(mass_balance_kg(faulty), before, 1e-9 * throughput);
}

TEST(EngineModel, PartLoadLandsInTheReferenceTable) {
  EngineTestCell cell({.config = kPartLoad, .lambda_target = 1.0});
  cell.run(2.0);
  std::printf("part load, 2500 rpm: MAP %.3f bar, torque %.1f N m, eta_ig %.3f, lambda %.3f, T_em %.0f K\n",
              cell.value("sensors.map") / 1e5, cell.value("sensors.torque_brake_avg"), cell.value("cyl1.eta_ig"),
              cell.value("sensors.lambda"), cell.value("sensors.T_em"));
  EXPECT_GE(cell.value("sensors.map"), 0.4e5);
  EXPECT_LE(cell.value("sensors.map"), 0.6e5);
  for (int c = 1; c <= 4; ++c) {
    const std::string cyl = "cyl" + std::to_string(c);
    EXPECT_GE(cell.value(cyl + ".eta_ig"), 0.35) << cyl;
    EXPECT_LE(cell.value(cyl + ".eta_ig"), 0.40) << cyl;
    EXPECT_NEAR(cell.value(cyl + ".lambda_trapped"), 1.0, 0.02) << cyl;
  }
  // The exhaust gas, mixed in the manifold and carried to the sensor,
  // shows the same lambda the cylinders trapped.
  EXPECT_NEAR(cell.value("sensors.lambda"), 1.0, 0.02);
  EXPECT_GT(cell.value("sensors.torque_brake_avg"), 20.0);
}

// The wall film (x-tau, Aquino): of what is injected, the share X wets the
// port wall and evaporates with the time constant tau, the rest goes
// straight to the port vapour. After a step of 20 % in injected fuel:
// cylinder 1's film follows the x-tau solution driven by the model's own
// injection; the fuel it lets through rises at once by the direct share,
// then as the film fills; and the fuel the cylinder traps (its fuel mass
// when lambda_trapped is sampled, at IVC) rises no faster than that (the
// port vapour only delays it) and settles 20 % up.
TEST(EngineModel, AFuelStepReachesTheCylinderAsTheXTauWallFilmSays) {
  using models::engine::Cylinder;
  EngineTestCell cell({.config = kPartLoad});
  const auto cylinder = models::engine::CylinderParameters::read(
      config::load_parameters(testing::source_path("configs/params/engine.yaml")));
  const double X = cylinder.film_fraction, tau_s = cylinder.film_tau_s;
  const double h = 50e-6, cycle_s = 120.0 / cell.input("crankshaft.speed_setpoint");
  const double F0 = cell.input("cyl1.fuel_mass"), F1 = 1.2 * F0;  // kg per cycle
  std::size_t cyl1 = 0;
  while (cell.system().partition_name(cyl1) != "cyl1") ++cyl1;
  auto state = [&](Cylinder::X i) { return cell.system().state(cyl1)[i]; };
  cell.run(6.0);  // a settled film
  double last = cell.value("cyl1.lambda_trapped"), trapped_before = 0.0;
  // The x-tau solution, stepped beside the model from the model's film.
  double film = state(Cylinder::m_film), injected = state(Cylinder::m_inj), film_error = 0.0, film_peak = 0.0;
  // Per cycle of cylinder 1 after the step (IVC to IVC): the fuel the film
  // let through, and the trapped fuel.
  std::vector<double> passed, trapped_fuel;
  double passed_in_cycle = 0.0;
  bool stepped = false;
  cell.run(2.5, [&] {
    const double inj = state(Cylinder::m_inj), dinj = inj - injected;
    injected = inj;
    const double evaporated = film * (1.0 - std::exp(-h / tau_s));
    film += X * dinj - evaporated;
    passed_in_cycle += (1.0 - X) * dinj + evaporated;
    film_peak = std::max(film_peak, film);
    film_error = std::max(film_error, std::abs(state(Cylinder::m_film) - film));
    const double lambda = cell.value("cyl1.lambda_trapped");
    if (lambda == last) return;
    last = lambda;
    if (stepped) {
      passed.push_back(passed_in_cycle);
      trapped_fuel.push_back(state(Cylinder::m_fuel));
    } else {  // right after a cycle is trapped, before the next injection
      for (int c = 1; c <= 4; ++c) cell.set_input("cyl" + std::to_string(c) + ".fuel_mass", F1);
      stepped = true;
      trapped_before = state(Cylinder::m_fuel);
    }
    passed_in_cycle = 0.0;
  });
  EXPECT_LT(film_error, 0.01 * film_peak) << "the film does not follow x-tau";
  ASSERT_GT(trapped_fuel.size(), 40u);
  EXPECT_NEAR(passed.back() / F1, 1.0, 0.01);
  // 20 % more fuel trapped, and a little more: the residual gas keeps the
  // unburned share of a richer charge.
  EXPECT_NEAR(trapped_fuel.back() / trapped_before, 1.2, 0.03);
  // The first cycle after the step: the direct share, plus what the film
  // gained in it (at most X (1 - exp(-T/tau)) of the step).
  const double first = (passed[0] - F0) / (F1 - F0);
  EXPECT_GE(first, 1.0 - X - 0.02);
  EXPECT_LE(first, 1.0 - X * std::exp(-cycle_s / tau_s) + 0.02);
  double through_film = 0.0, trapped = 0.0;  // cumulative shares of the step
  for (std::size_t n = 0; n < 12; ++n) {
    through_film += (passed[n] - F0) / (F1 - F0);
    const double trapped_share = (trapped_fuel[n] - trapped_before) / (trapped_fuel.back() - trapped_before);
    trapped += trapped_share;
    std::printf("cycle %2zu after the step: %.3f of the step through the film, %.3f trapped\n", n + 1,
                (passed[n] - F0) / (F1 - F0), trapped_share);
    EXPECT_LE(trapped, through_film + 0.02) << "cycle " << n + 1;
  }
}

TEST(EngineModel, FullLoadAt3000RpmLandsInTheReferenceTable) {
  EngineTestCell cell({.config = kFullLoad, .lambda_target = 1.0});
  cell.run(6.0);  // the turbo settles slowly
  const double torque = cell.value("sensors.torque_brake_avg");
  std::printf("full load, 3000 rpm: torque %.1f N m, MAP %.3f bar, turbo %.0f rpm, T_em %.0f K, eta_ig %.3f, "
              "p_peak %.1f bar\n",
              torque, cell.value("sensors.map") / 1e5, cell.value("sensors.turbo_speed"), cell.value("sensors.T_em"),
              cell.value("cyl1.eta_ig"), cell.value("cyl1.p_peak") / 1e5);
  EXPECT_NEAR(torque, 300.0, 30.0);
  EXPECT_GE(cell.value("sensors.map"), 1.7e5);
  EXPECT_LE(cell.value("sensors.map"), 2.0e5);
  EXPECT_GE(cell.value("sensors.turbo_speed"), 120e3);
  EXPECT_LE(cell.value("sensors.turbo_speed"), 220e3);
  // The thermocouple's reading: the gas itself pulsates by ~100 K in a cycle.
  EXPECT_GE(cell.value("sensors.T_em"), 1100.0);
  EXPECT_LE(cell.value("sensors.T_em"), 1250.0);
  for (int c = 1; c <= 4; ++c) {
    const std::string cyl = "cyl" + std::to_string(c);
    EXPECT_GE(cell.value(cyl + ".eta_ig"), 0.35) << cyl;
    EXPECT_LE(cell.value(cyl + ".eta_ig"), 0.40) << cyl;
    EXPECT_GE(cell.value(cyl + ".p_peak"), 70e5) << cyl;
    EXPECT_LE(cell.value(cyl + ".p_peak"), 110e5) << cyl;
  }
}

TEST(EngineModel, ThrottleTipInRaisesMapAndTorqueWithPlausibleTimeConstants) {
  EngineTestCell cell({.config = kPartLoad, .lambda_target = 1.0});
  cell.run(1.5);
  const double map0 = cell.value("sensors.map"), torque0 = cell.value("sensors.torque_brake_avg");
  cell.set_input("airpath.throttle_cmd", 2.0 * cell.input("airpath.throttle_cmd"));
  std::vector<double> t, map;
  const double t_step = cell.time_s();
  cell.run(1.0, [&] {
    t.push_back(cell.time_s() - t_step);
    map.push_back(cell.value("sensors.map"));
  });
  const double map1 = map.back(), torque1 = cell.value("sensors.torque_brake_avg");
  EXPECT_GT(map1, 1.2 * map0);
  EXPECT_GT(torque1, 1.2 * torque0);
  // 63 % of the MAP rise: the throttle actuator (0.1 s) plus manifold filling.
  std::size_t i = 0;
  while (i < map.size() && map[i] < map0 + 0.63 * (map1 - map0)) ++i;
  ASSERT_LT(i, map.size());
  std::printf("tip-in, throttle x2: MAP %.3f -> %.3f bar (63 %% after %.0f ms), torque %.1f -> %.1f N m\n", map0 / 1e5,
              map1 / 1e5, 1e3 * t[i], torque0, torque1);
  EXPECT_GT(t[i], 0.05);
  EXPECT_LT(t[i], 0.4);
}

// Free running: the crankshaft integrates the cylinders' torque (their
// step mean across partitions) less friction and the load.
TEST(EngineModel, FreeRunningEngineSpeedsUpUnloadedAndSlowsUnderLoad) {
  for (bool loaded : {false, true}) {
    EngineTestCell cell({.config = kPartLoad, .lambda_target = 1.0, .parameters = {{"crankshaft.free_running", 1.0}}});
    cell.set_input("crankshaft.load_torque", loaded ? 150.0 : 0.0);
    cell.run(0.1);
    const double n0 = cell.value("sensors.engine_speed");
    cell.run(0.3);
    const double n1 = cell.value("sensors.engine_speed");
    if (loaded) {
      EXPECT_LT(n1, n0 - 50.0);
    } else {
      EXPECT_GT(n1, n0 + 50.0);
    }
  }
}

struct Trace {
  std::vector<double> map, torque, lambda;
};

Trace two_cycles(const TestCellOptions& o) {
  EngineTestCell cell(o);
  cell.run(0.5);
  Trace tr;
  cell.run(0.096, [&] {
    tr.map.push_back(cell.value("sensors.map"));
    tr.torque.push_back(cell.value("sensors.torque_brake"));
    tr.lambda.push_back(cell.value("airpath.lambda_em"));
  });
  return tr;
}

// Mean absolute difference relative to the reference's mean magnitude.
double relative_error(const std::vector<double>& y, const std::vector<double>& ref) {
  double d = 0.0, r = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) d += std::abs(y[i] - ref[i]), r += std::abs(ref[i]);
  return d / r;
}

struct Errors {
  double map, torque, lambda;
};

Errors against_monolithic(const TestCellOptions& partitioned) {
  const Trace mono = two_cycles({.config = kPartLoad, .monolithic = true});
  const Trace part = two_cycles(partitioned);
  EXPECT_EQ(mono.map.size(), part.map.size());
  const Errors e{relative_error(part.map, mono.map), relative_error(part.torque, mono.torque),
                 relative_error(part.lambda, mono.lambda)};
  std::printf("partitioned (%s) vs monolithic, 50 us, two cycles: MAP %.3f %%, torque %.3f %%, lambda %.3f %%\n",
              executive::to_string(partitioned.coupling), 100 * e.map, 100 * e.torque,
              100 * e.lambda);
  EXPECT_GT(e.map, 0.0);  // two different computations, not one twice
  return e;
}

// The paper's case 2 (Table 2): about 1 % or better on every signal. Strict
// coupling with the cylinders first: the airpath reads this step's exchange.
TEST(EngineModel, PartitionedStrictAgreesWithMonolithicAt50usWithinOnePercent) {
  const Errors e = against_monolithic({.config = kPartLoad,
                                       .coupling = executive::Coupling::strict,
                                       .order = {"cyl1", "cyl2", "cyl3", "cyl4", "airpath"}});
  EXPECT_LT(e.map, 0.01);
  EXPECT_LT(e.torque, 0.01);
  EXPECT_LT(e.lambda, 0.01);
}

// Relaxed: every signal one step old. The pulsating torque carries that
// delay; the paper's relaxed case had 7.32 % on torque.
TEST(EngineModel, PartitionedRelaxedAgreesWithMonolithicAt50us) {
  const Errors e = against_monolithic({.config = kPartLoad});
  EXPECT_LT(e.map, 0.01);
  EXPECT_LT(e.lambda, 0.01);
  EXPECT_LT(e.torque, 0.0732);
}

// The first-order hold extrapolates the exchanged values over the step:
// most of the relaxed delay's torque error goes (3.1 % -> 0.13 % on the
// development VM), MAP comes closer (0.18 -> 0.14 %), lambda stays within
// a hundredth of a per cent (0.006 -> 0.003 %). The cylinders' peak
// pressures, which change only at their sample, reach the friction model
// held, not extrapolated.
TEST(EngineModel, AFirstOrderHoldTakesMostOfTheRelaxedDelayOutOfTheTorque) {
  const Errors zero = against_monolithic({.config = kPartLoad});
  const Errors first = against_monolithic({.config = kPartLoad, .input_hold = executive::InputHold::first});
  EXPECT_LT(first.torque, 0.25 * zero.torque);
  EXPECT_LT(first.map, zero.map);
  EXPECT_LT(first.lambda, 1e-4);

  EngineTestCell cell({.config = kPartLoad, .input_hold = executive::InputHold::first});
  const auto& sys = cell.system();
  const std::size_t airpath = 0;
  ASSERT_EQ(sys.partition_name(airpath), "airpath");
  const auto& inputs = sys.partition_system(airpath).inputs();
  const std::size_t p_peak = models::find_port(inputs, "friction.p_peak_1");
  const std::size_t flow = models::find_port(inputs, "airpath.mdot_iv_1");
  ASSERT_NE(p_peak, models::npos);
  ASSERT_NE(flow, models::npos);
  double peak_rate = 0.0, flow_rate = 0.0;
  cell.run(0.1, [&] {
    peak_rate = std::max(peak_rate, std::abs(sys.input_rates(airpath)[p_peak]));
    flow_rate = std::max(flow_rate, std::abs(sys.input_rates(airpath)[flow]));
  });
  EXPECT_EQ(peak_rate, 0.0);
  EXPECT_GT(flow_rate, 0.0);
}

// MAP over the second 0.1 s (after the start transient), sampled every
// `sample_s` of simulated time.
std::vector<double> map_trace(const TestCellOptions& o, double sample_s) {
  EngineTestCell cell(o);
  std::vector<double> map;
  const auto every = std::llround(sample_s / o.communication_step_s);
  cell.run(0.2, [&] {
    const auto k = std::llround(cell.time_s() / o.communication_step_s);
    if (cell.time_s() >= 0.1 && k % every == 0) map.push_back(cell.value("sensors.map"));
  });
  return map;
}

// CVODE (BDF, the paper's variable-step counterpart) on the engine at a
// 500 us communication step: every valve, combustion and injection event is
// a root it stops on, and monolithic its MAP matches the RK4 50 us reference.
TEST(EngineModel, AnEventDenseRunWithCvodeCompletesAndReportsItsEvents) {
  solvers::SolverSettings cvode{"cvode_bdf", 500e-6};
  cvode.rtol = 1e-5;
  cvode.atol = 1e-5;
  const TestCellOptions partitioned{.config = kPartLoad, .communication_step_s = 500e-6, .solver = cvode};
  EngineTestCell cell(partitioned);
  cell.run(0.2);
  for (std::size_t i = 1; i < 5; ++i) {
    const auto& st = cell.system().solver_stats(i);
    // 0.2 s = 4.17 cycles of 12 events
    EXPECT_GE(st.events_located, 48u) << cell.system().partition_name(i);
    EXPECT_LE(st.events_located, 5 * 14u) << cell.system().partition_name(i);
    EXPECT_GT(st.jacobian_evaluations, 0u);
  }
  const auto reference = map_trace({.config = kPartLoad, .monolithic = true}, 500e-6);
  TestCellOptions monolithic = partitioned;
  monolithic.monolithic = true;
  const double solver_only = relative_error(map_trace(monolithic, 500e-6), reference);
  const double with_coupling = relative_error(map_trace(partitioned, 500e-6), reference);
  const auto& st = cell.system().solver_stats(1);
  std::printf("CVODE BDF 1e-5, 500 us, vs monolithic RK4 50 us, MAP over 0.1-0.2 s: monolithic %.3f %%, "
              "partitioned relaxed %.3f %%; cyl1: %llu steps, %llu RHS, %llu events, mean step %.1f us\n",
              100 * solver_only, 100 * with_coupling, static_cast<unsigned long long>(st.steps),
              static_cast<unsigned long long>(st.rhs_evaluations), static_cast<unsigned long long>(st.events_located),
              1e6 * st.mean_step_s());
  EXPECT_LT(solver_only, 0.003);  // the paper's 0.3 % on MAP
  // Relaxed coupling at 500 us (7.5 CAD at 2500 rpm) costs far more than
  // the solver; measured, not bounded here: issue 9's experiments.
  EXPECT_GT(with_coupling, solver_only);
}

TEST(EngineModel, EveryCylinderEventIsLocatedEachCycle) {
  EngineTestCell cell({.config = kPartLoad});
  cell.run(0.1);
  std::vector<std::uint64_t> before;
  for (std::size_t i = 0; i < 5; ++i) before.push_back(cell.system().solver_stats(i).events_located);
  cell.run(0.048);
  for (std::size_t i = 1; i < 5; ++i) {
    const auto events = cell.system().solver_stats(i).events_located - before[i];
    // IVO, IVC, EVO, EVC, SOC, EOC, SOI, EOI, TDC, both BDCs, peak sample:
    // 12 distinct angles; at EVO and TDC one window closes as another opens,
    // located as one point or as two a rounding error apart.
    EXPECT_GE(events, 12u) << cell.system().partition_name(i);
    EXPECT_LE(events, 14u) << cell.system().partition_name(i);
  }
}

// Each engine component's ports, in order, as "name [unit]" and, for a
// rate, "-> integral": the names the wiring, the logs and the CAN map use.
std::vector<std::string> port_list(std::span<const models::Port> ports) {
  std::vector<std::string> list;
  for (const auto& p : ports) list.push_back(p.name + " [" + p.unit + "]" + (p.integral.empty() ? "" : " -> " + p.integral));
  return list;
}

std::shared_ptr<const models::Subsystem> component(const models::Model& m, std::string_view name) {
  for (const auto& c : m.components)
    if (c->name() == name) return c;
  throw std::invalid_argument("no component " + std::string(name));
}

models::Model engine() {
  return models::engine::make_engine(config::load_parameters(source_path("configs/params/engine.yaml")));
}

TEST(EngineComponents, KeepTheirPortNamesUnitsIntegralsAndOrder) {
  const models::Model m = engine();
  using L = std::vector<std::string>;
  EXPECT_EQ(port_list(component(m, "cyl2")->inputs()),
            (L{"p_im [Pa]", "T_im [K]", "p_em [Pa]", "T_em [K]", "F_em [1]", "omega [rad/s]", "cam_in [deg]",
               "cam_ex [deg]", "spark_adv [deg]", "fuel_mass [kg]", "misfire [1]", "injector_flow_fraction [1]"}));
  EXPECT_EQ(port_list(component(m, "cyl2")->outputs()),
            (L{"p [Pa]", "T [K]", "V [m3]", "theta_deg [deg]", "x_burned [1]", "mdot_iv [kg/s] -> m_iv",
               "m_iv [kg]", "Hdot_iv [W] -> H_iv", "H_iv [J]", "mdot_ev [kg/s] -> m_ev", "m_ev [kg]",
               "Hdot_ev [W] -> H_ev", "H_ev [J]", "Fdot_ev [kg/s] -> F_ev", "F_ev [kg]", "tau_ind [N m] -> J_ind",
               "J_ind [N m s]", "imep_net [Pa]", "imep_gross [Pa]", "eta_ig [1]", "lambda_trapped [1]",
               "m_trapped [kg]", "p_peak [Pa]", "m_total [kg]", "m_injected [kg]"}));
  // The per-cylinder inputs follow the fixed ones, one group per cylinder.
  const L airpath_in = port_list(component(m, "airpath")->inputs());
  ASSERT_EQ(airpath_in.size(), 5u + 5u * models::engine::kCylinders);
  EXPECT_EQ(L(airpath_in.begin(), airpath_in.begin() + 11),
            (L{"throttle_cmd [%]", "wastegate_cmd [1]", "cam_in_cmd [deg]", "cam_ex_cmd [deg]", "boost_leak_area [m2]",
               "mdot_iv_1 [kg/s]", "Hdot_iv_1 [W]", "mdot_ev_1 [kg/s]", "Hdot_ev_1 [W]", "Fdot_ev_1 [kg/s]",
               "mdot_iv_2 [kg/s]"}));
  // Only the fault inputs have a start: every other input must be given.
  for (const models::Port& p : component(m, "cyl2")->inputs())
    EXPECT_EQ(p.start.has_value(), p.name == "misfire" || p.name == "injector_flow_fraction") << p.name;
  EXPECT_EQ(component(m, "cyl2")->inputs()[10].start, 0.0);
  EXPECT_EQ(component(m, "cyl2")->inputs()[11].start, 1.0);
  EXPECT_EQ(component(m, "airpath")->inputs()[4].start, 0.0);
  EXPECT_EQ(airpath_in.back(), "Fdot_ev_4 [kg/s]");
  // Sensors: three states named apart from the index the code uses.
  EXPECT_EQ(port_list(component(m, "sensors")->states()),
            (L{"lambda_d1 [1]", "lambda_d2 [1]", "lambda_d3 [1]", "lambda [1]", "T_em [K]", "E_brake [J]",
               "E_brake_cycle_start [J]", "torque_brake_avg [N m]", "E_ind [J]", "E_ind_cycle_start [J]",
               "torque_ind_avg [N m]"}));
  EXPECT_EQ(port_list(component(m, "friction")->inputs()),
            (L{"omega [rad/s]", "p_peak_1 [Pa]", "p_peak_2 [Pa]", "p_peak_3 [Pa]", "p_peak_4 [Pa]"}));
  EXPECT_TRUE(component(m, "friction")->states().empty());
  EXPECT_EQ(component(m, "crankshaft")->states()[1].nominal, 300.0);
  EXPECT_EQ(component(m, "cyl1")->states()[models::engine::Cylinder::p_peak].nominal, 5e6);
}

// Every output, derivative and event indicator a component declares, it
// computes: a slot left at a sentinel would be a port its code forgot (or
// an index that no longer matches its table).
TEST(EngineComponents, WriteEveryOutputDerivativeAndIndicatorTheyDeclare) {
  const models::Model m = engine();
  for (const auto& c : m.components) {
    std::vector<double> x(c->num_states()), u(c->num_inputs(), 1.0);
    c->initial_state(x);
    auto unwritten = [&](std::size_t n, auto&& evaluate) {
      std::vector<std::size_t> left;
      std::vector<double> a(n, -1.25e300), b(n, 3.5e299);  // two sentinels: a real value cannot be both
      evaluate(a);
      evaluate(b);
      for (std::size_t i = 0; i < n; ++i)
        if (a[i] == -1.25e300 && b[i] == 3.5e299) left.push_back(i);
      return left;
    };
    const std::vector<std::size_t> none;
    EXPECT_EQ(unwritten(c->num_outputs(), [&](std::vector<double>& y) { c->outputs(0.0, x, u, y); }), none)
        << c->name() << " outputs";
    EXPECT_EQ(unwritten(c->num_states(), [&](std::vector<double>& dx) { c->derivatives(0.0, x, u, dx); }), none)
        << c->name() << " derivatives";
    EXPECT_EQ(unwritten(c->num_event_indicators(), [&](std::vector<double>& g) { c->event_indicators(0.0, x, u, g); }),
              none)
        << c->name() << " event indicators";
  }
}

// The contract of EventKind on every engine component and on the engine's
// diagrams (monolithic and the paper's partitions: a held state an output
// wires into another component's derivative counts there), at a few
// points of the cycle: a sample crossing's update sets held states only,
// and no derivative reads them; a smooth crossing's update sets nothing; a
// held state's derivative is zero. (A solver keeps its history across the
// crossings that are not restart: it must lose nothing by it.)
void expect_event_kinds_kept(const models::Subsystem& c) {
  std::vector<double> x0(c.num_states()), u(c.num_inputs(), 1.0);
  c.initial_state(x0);
  auto is_angle = [&](std::size_t j) {
    const std::string& n = c.states()[j].name;
    return n == "theta" || n.ends_with(".theta");
  };
  for (double dtheta : {0.0, 1.0, 2.5, 4.0}) {  // rad: other phases of the cycle
    std::vector<double> x = x0;
    for (std::size_t j = 0; j < x.size(); ++j)
      if (is_angle(j)) x[j] += dtheta;
    std::vector<double> dx(x.size()), dx_moved(x.size());
    c.derivatives(0.0, x, u, dx);
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (c.states()[j].held) {
        EXPECT_EQ(dx[j], 0.0) << c.name() << "." << c.states()[j].name;
      }
    }
    for (std::size_t i = 0; i < c.num_event_indicators(); ++i)
      for (models::Crossing d : {models::Crossing::rising, models::Crossing::falling}) {
        const models::EventKind kind = c.event_kind(i, d);
        if (kind == models::EventKind::restart) continue;
        std::vector<models::Crossing> crossed(c.num_event_indicators(), models::Crossing::none);
        crossed[i] = d;
        std::vector<double> after = x;
        c.discrete_update(0.0, after, u, crossed);
        for (std::size_t j = 0; j < x.size(); ++j) {
          if (after[j] == x[j]) continue;
          const std::string what = std::string(c.name()) + " indicator " + std::to_string(i) +
                                   (d == models::Crossing::rising ? " rising" : " falling") + " sets " +
                                   c.states()[j].name;
          EXPECT_EQ(kind, models::EventKind::sample) << what << " but is smooth";
          EXPECT_TRUE(c.states()[j].held) << what << ", which is not held";
          std::vector<double> moved = x;
          moved[j] = after[j] != 0.0 ? 2.0 * after[j] : 1.0;
          c.derivatives(0.0, moved, u, dx_moved);
          EXPECT_EQ(dx_moved, dx) << what << ", which a derivative reads";
        }
      }
  }
}

TEST(EngineComponents, SampleAndSmoothCrossingsSetOnlyHeldStatesThatNoDerivativeReads) {
  const models::Model m = engine();
  for (const auto& c : m.components) expect_event_kinds_kept(*c);
  for (const models::Grouping& g : {models::single_partition(m, "monolithic"), models::partitioned(m)})
    for (const auto& p : models::assemble(m, g).partitions) expect_event_kinds_kept(*p.system);
}

}  // namespace
}  // namespace hilsim::testing
