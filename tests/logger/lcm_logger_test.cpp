#include "hilsim/logger/lcm_logger.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <map>

#include "hilsim/config/yaml_schema.hpp"
#include "hilsim_lcm/can_frame_t.hpp"
#include "hilsim_lcm/run_event_t.hpp"
#include "hilsim_lcm/log_summary_t.hpp"
#include "hilsim_lcm/partition_signals_t.hpp"
#include "hilsim_lcm/run_metadata_t.hpp"
#include "hilsim_lcm/signal_catalog_t.hpp"
#include "hilsim_lcm/step_timing_t.hpp"
#include "two_lags_exact.hpp"

namespace hilsim::logger {
namespace {

namespace fs = std::filesystem;
using executive::CoupledSystem;

CoupledSystem two_lags() {
  models::Model m = testing::two_lags_model(0.5);
  return CoupledSystem(models::assemble(m, models::one_partition_per_component(m)),
                       {{"lag1", {"rk4", 5e-4}}, {"lag2", {"rk4", 5e-4}}}, executive::Coupling::relaxed, 1e-3,
                       {{"lag1.u", 1.0}});
}

// One worker per lag, unprivileged (tests must not need SCHED_FIFO).
std::vector<executive::WorkerSetup> two_workers() { return {{{-1, 0, false}, {0}}, {{-1, 0, false}, {1}}}; }

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/hilsim_lcm_XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string url() const { return resolve_url("", path.string()); }
  std::string log() const { return (path / "run.lcmlog").string(); }
};

// The log's messages per channel, in order, and the channel order.
struct Log {
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> by_channel;
  std::vector<std::string> order;
  template <class T>
  std::vector<T> all(const std::string& channel) const {
    std::vector<T> out;
    if (!by_channel.count(channel)) return out;
    for (const auto& bytes : by_channel.at(channel)) {
      T msg;
      EXPECT_GE(msg.decode(bytes.data(), 0, static_cast<int>(bytes.size())), 0) << channel;
      out.push_back(msg);
    }
    return out;
  }
};

Log read_log(const std::string& path) {
  lcm::LogFile file(path, "r");
  EXPECT_TRUE(file.good()) << path;
  Log log;
  for (const lcm::LogEvent* e = file.readNextEvent(); e; e = file.readNextEvent()) {
    const auto* data = static_cast<const std::uint8_t*>(e->data);
    log.by_channel[e->channel].emplace_back(data, data + e->datalen);
    log.order.push_back(e->channel);
  }
  return log;
}

// Copies every output of every step, for comparison with the log.
class Recorder final : public executive::Observer {
 public:
  void on_step_end(std::int64_t k, const CoupledSystem& s) override {
    y[0].push_back(s.outputs(0, k)[0]);
    y[1].push_back(s.outputs(1, k)[0]);
  }
  std::vector<double> y[2];
};

LoggerSettings settings(const TempDir& dir) {
  LoggerSettings s;
  s.url = dir.url();
  s.ring_capacity = 4096;
  s.drain_period_s = 0.002;
  return s;
}

executive::RunResult run(CoupledSystem& sys, LcmLogger& log, executive::Mode mode, std::int64_t steps,
                         std::vector<executive::Observer*> observers = {}) {
  executive::ExecutiveSettings es;
  es.mode = mode;
  es.steps = steps;
  es.workers = two_workers();
  es.probes = {&log};
  executive::Executive exec(sys, es, std::move(observers));
  log.start({"test", "test.yaml", "two_lags", "partitioned", "afap", 1.0, steps});
  std::atomic<bool> stop{false};
  executive::RunResult r = exec.run(stop);
  log.stop(r.steps_done);
  return r;
}

TEST(LcmLogger, LogsEveryStepOfEveryPartitionWithTheirNamesUnitsAndTiming) {
  TempDir dir;
  auto sys = two_lags();
  LcmLogger log(sys, two_workers(), {}, settings(dir));
  Recorder rec;
  constexpr std::int64_t kSteps = 2000;
  ASSERT_EQ(run(sys, log, executive::Mode::afap, kSteps, {&rec}).steps_done, kSteps);

  const Log l = read_log(dir.log());
  ASSERT_FALSE(l.order.empty());
  EXPECT_EQ(l.order.front(), "HILSIM_RUN");
  EXPECT_EQ(l.order.back(), "HILSIM_SUMMARY");
  const auto meta = l.all<hilsim_lcm::run_metadata_t>("HILSIM_RUN").at(0);
  EXPECT_EQ(meta.partitions, (std::vector<std::string>{"lag1", "lag2"}));
  EXPECT_EQ(meta.partition_worker, (std::vector<std::int16_t>{0, 1}));
  EXPECT_EQ(meta.channels, (std::vector<std::string>{"HILSIM_SIGNALS_lag1", "HILSIM_SIGNALS_lag2",
                                                      "HILSIM_TIMING_W0", "HILSIM_TIMING_W1"}));
  EXPECT_EQ(meta.steps, kSteps);
  EXPECT_DOUBLE_EQ(meta.communication_step_s, 1e-3);

  const auto catalogs = l.all<hilsim_lcm::signal_catalog_t>("HILSIM_CATALOG");
  ASSERT_EQ(catalogs.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(catalogs[i].partition, sys.partition_name(i));
    const auto& ports = sys.partition_system(i).outputs();
    ASSERT_EQ(catalogs[i].names.size(), ports.size());
    EXPECT_EQ(catalogs[i].names[0], ports[0].name);
    EXPECT_EQ(catalogs[i].units[0], ports[0].unit);
  }

  for (std::size_t i = 0; i < 2; ++i) {
    const auto sig = l.all<hilsim_lcm::partition_signals_t>(signals_channel(sys.partition_name(i)));
    ASSERT_EQ(sig.size(), static_cast<std::size_t>(kSteps));
    for (std::int64_t k = 0; k < kSteps; ++k) {
      const auto& m = sig[static_cast<std::size_t>(k)];
      ASSERT_EQ(m.seq, k);
      ASSERT_EQ(m.step, k);
      ASSERT_DOUBLE_EQ(m.t_s, static_cast<double>(k) * 1e-3);
      ASSERT_EQ(m.values.at(0), rec.y[i][static_cast<std::size_t>(k)]) << "step " << k;  // bit for bit
    }
  }
  for (std::size_t w = 0; w < 2; ++w) {
    const auto t = l.all<hilsim_lcm::step_timing_t>(timing_channel(w));
    ASSERT_EQ(t.size(), static_cast<std::size_t>(kSteps));
    for (std::int64_t k = 0; k < kSteps; ++k) {
      const auto& m = t[static_cast<std::size_t>(k)];
      ASSERT_EQ(m.seq, k);
      ASSERT_EQ(m.worker, static_cast<std::int16_t>(w));
      ASSERT_EQ(m.wake_latency_ns, 0);  // as fast as possible
      ASSERT_FALSE(m.overrun);
      ASSERT_EQ(m.partition_execution_ns.size(), 1u);
      ASSERT_GT(m.partition_execution_ns[0], 0);
      ASSERT_GE(m.execution_ns, m.partition_execution_ns[0]);
    }
  }
  const auto summary = l.all<hilsim_lcm::log_summary_t>("HILSIM_SUMMARY").at(0);
  EXPECT_EQ(summary.steps_done, kSteps);
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_EQ(summary.offered[c], kSteps);
    EXPECT_EQ(summary.published[c], kSteps);
    EXPECT_EQ(summary.dropped[c], 0);
  }
  EXPECT_EQ(log.stats().dropped(), 0u);
}

TEST(LcmLogger, DecimatesPerChannel) {
  TempDir dir;
  auto sys = two_lags();
  LoggerSettings s = settings(dir);
  s.every = {{"HILSIM_SIGNALS_lag2", 7, "x.yaml:3:5"}};
  s.every_n_steps = 2;
  LcmLogger log(sys, two_workers(), {}, s);
  run(sys, log, executive::Mode::afap, 100);
  const Log l = read_log(dir.log());
  const auto lag1 = l.all<hilsim_lcm::partition_signals_t>("HILSIM_SIGNALS_lag1");
  const auto lag2 = l.all<hilsim_lcm::partition_signals_t>("HILSIM_SIGNALS_lag2");
  ASSERT_EQ(lag1.size(), 50u);
  ASSERT_EQ(lag2.size(), 15u);  // steps 0, 7, ..., 98
  for (std::size_t n = 0; n < lag2.size(); ++n) {
    EXPECT_EQ(lag2[n].seq, static_cast<std::int64_t>(n));
    EXPECT_EQ(lag2[n].step, static_cast<std::int64_t>(7 * n));
  }
  EXPECT_EQ(l.all<hilsim_lcm::step_timing_t>("HILSIM_TIMING_W1").size(), 50u);
  EXPECT_EQ(l.all<hilsim_lcm::signal_catalog_t>("HILSIM_CATALOG").at(1).every_n_steps, 7);
}

// A ring too small for the logger's pace, in real time: every record is
// either in the log or counted as dropped, and no worker ever waits for the
// logger. The logger drains every 5 s, so a push that waited for room would
// hold its step for seconds; the check is on that, not on the overrun count,
// which a loaded shared machine moves by itself (seen: 1-2 of 300 steps at
// 1 ms under ctest -j2, SCHED_OTHER workers).
TEST(LcmLogger, AFullRingDropsAndCountsWithoutDelayingTheWorkers) {
  TempDir dir;
  auto sys = two_lags();
  LoggerSettings s = settings(dir);
  s.ring_capacity = 4;
  s.drain_period_s = 5.0;  // the logger sleeps through the run; stop() drains the 4
  LcmLogger log(sys, two_workers(), {}, s);
  constexpr std::int64_t kSteps = 300;
  const executive::RunResult r = run(sys, log, executive::Mode::realtime, kSteps);
  ASSERT_EQ(r.steps_done, kSteps);
  for (const auto& w : r.workers)
    EXPECT_LT(w.execution.max_ns(), 500'000'000) << "a step waited for the logger's drain";
  EXPECT_LT(r.wall_time_s, 2.5) << "300 steps of 1 ms took as long as a drain period";
  for (const ChannelStats& c : log.stats().channels) {
    EXPECT_EQ(c.offered, static_cast<std::uint64_t>(kSteps)) << c.name;
    EXPECT_EQ(c.dropped, static_cast<std::uint64_t>(kSteps - 4)) << c.name;
    EXPECT_EQ(c.published, 4u) << c.name;
  }
  const Log l = read_log(dir.log());
  const auto lag1 = l.all<hilsim_lcm::partition_signals_t>("HILSIM_SIGNALS_lag1");
  ASSERT_EQ(lag1.size(), 4u);
  for (std::int64_t n = 0; n < 4; ++n) EXPECT_EQ(lag1[static_cast<std::size_t>(n)].seq, n);
  const auto summary = l.all<hilsim_lcm::log_summary_t>("HILSIM_SUMMARY").at(0);
  EXPECT_EQ(summary.dropped[0], kSteps - 4);
}

// The logger records any producer's events in the producer's own names,
// knowing nothing of what produced them.
TEST(LcmLogger, EventsCarryTheProducersNamesAndValues) {
  TempDir dir;
  auto sys = two_lags();
  executive::EventCatalog bus{"can_bridge", {"fault", "failsafe_left", "status"}, {"ECU_Airpath", "ECU_Fuel"},
                              {0x200, 0x202}, {"timeout", "bad checksum"}, {"frames_sent", "frames_accepted"}};
  executive::EventCatalog other{"fault_insertion", {"injected"}, {}, {}, {}, {}};
  LcmLogger log(sys, two_workers(), {other, bus}, settings(dir));
  log.start({"test", "test.yaml", "two_lags", "partitioned", "realtime", 1.0, 10});
  log.on_event(1, {0, 1, 0, 1200, {10, 20}});
  log.on_event(1, {1, 1, -1, 1400, {11, 21}});
  log.on_event(1, {2, -1, -1, 2000, {12, 22}});
  log.on_event(0, {0, -1, -1, 2100, {}});
  log.stop(10);
  const auto ev = read_log(dir.log()).all<hilsim_lcm::run_event_t>(kEventsChannel);
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_EQ(ev[0].producer, "can_bridge");
  EXPECT_EQ(ev[0].kind, "fault");
  EXPECT_EQ(ev[0].subject, "ECU_Fuel");
  EXPECT_EQ(ev[0].subject_id, 0x202);
  EXPECT_EQ(ev[0].detail, "timeout");
  EXPECT_DOUBLE_EQ(ev[0].t_s, 1.2);
  EXPECT_EQ(ev[0].value_names, (std::vector<std::string>{"frames_sent", "frames_accepted"}));
  EXPECT_EQ(ev[0].values, (std::vector<double>{10, 20}));
  EXPECT_EQ(ev[1].kind, "failsafe_left");
  EXPECT_EQ(ev[1].detail, "");
  EXPECT_EQ(ev[2].kind, "status");
  EXPECT_EQ(ev[2].subject, "");
  EXPECT_EQ(ev[2].subject_id, 0);
  EXPECT_EQ(ev[3].producer, "fault_insertion");
  EXPECT_EQ(ev[3].kind, "injected");
  EXPECT_EQ(ev[3].num_values, 0);
  for (std::int64_t n = 0; n < 4; ++n) EXPECT_EQ(ev[static_cast<std::size_t>(n)].seq, n);
}

// A producer of frames (the CAN bridge) gets its bus logged on HILSIM_CAN, byte for byte, at the
// steps it gives; a full ring drops frames and counts them like any other record.
TEST(LcmLogger, AProducersFramesAreLoggedExactlyOnTheirOwnChannel) {
  TempDir dir;
  auto sys = two_lags();
  executive::EventCatalog bus{"can_bridge", {"status"}, {}, {}, {}, {}, true};
  LoggerSettings s = settings(dir);
  s.ring_capacity = 3;
  s.drain_period_s = 5.0;  // the logger sleeps through it; stop() drains the 3
  LcmLogger log(sys, two_workers(), {bus}, s);
  log.start({"test", "test.yaml", "two_lags", "partitioned", "realtime", 1.0, 10});
  executive::BusFrame tx{200, 0x100, false, true, 8, {0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF}};
  executive::BusFrame rx{400, 0x1ABCDEF0, true, false, 3, {0xFF, 0x00, 0x80}};
  log.on_frame(0, tx);
  log.on_frame(0, rx);
  log.on_frame(0, tx);
  log.on_frame(0, rx);  // the ring holds 3
  log.on_event(0, {0, -1, -1, 400, {}});
  log.stop(10);
  const Log l = read_log(dir.log());
  const auto frames = l.all<hilsim_lcm::can_frame_t>(kFramesChannel);
  ASSERT_EQ(frames.size(), 3u);
  const auto& a = frames[0];
  EXPECT_EQ(a.seq, 0);
  EXPECT_EQ(a.step, 200);
  EXPECT_DOUBLE_EQ(a.t_s, 0.2);
  EXPECT_EQ(a.id, 0x100);
  EXPECT_FALSE(a.extended);
  EXPECT_TRUE(a.transmitted);
  EXPECT_EQ(a.length, 8);
  EXPECT_EQ(std::vector<std::uint8_t>(a.data, a.data + 8), std::vector<std::uint8_t>(tx.data.begin(), tx.data.end()));
  const auto& b = frames[1];
  EXPECT_EQ(b.id, 0x1ABCDEF0);
  EXPECT_TRUE(b.extended);
  EXPECT_FALSE(b.transmitted);
  EXPECT_EQ(b.length, 3);
  EXPECT_EQ(std::vector<std::uint8_t>(b.data, b.data + 8), (std::vector<std::uint8_t>{0xFF, 0x00, 0x80, 0, 0, 0, 0, 0}));
  EXPECT_EQ(frames[2].seq, 2);
  // Its own channel: the events' (HILSIM_EVENTS) hold only the event, the summary counts the drop.
  EXPECT_EQ(l.all<hilsim_lcm::run_event_t>(kEventsChannel).size(), 1u);
  const auto meta = l.all<hilsim_lcm::run_metadata_t>("HILSIM_RUN").at(0);
  EXPECT_EQ(meta.channels.back(), kFramesChannel);
  const auto summary = l.all<hilsim_lcm::log_summary_t>("HILSIM_SUMMARY").at(0);
  const auto at = std::find(summary.channels.begin(), summary.channels.end(), kFramesChannel) - summary.channels.begin();
  EXPECT_EQ(summary.offered.at(static_cast<std::size_t>(at)), 4);
  EXPECT_EQ(summary.dropped.at(static_cast<std::size_t>(at)), 1);
  EXPECT_EQ(log.stats().dropped(), 1u);
}

TEST(LcmLogger, NoProducerOfFramesNoFramesChannel) {
  TempDir dir;
  auto sys = two_lags();
  LcmLogger log(sys, two_workers(), {executive::EventCatalog{"fault_insertion", {"injected"}, {}, {}, {}, {}}},
                settings(dir));
  log.start({"test", "test.yaml", "two_lags", "partitioned", "afap", 1.0, 10});
  log.on_frame(0, {});
  log.stop(10);
  const Log l = read_log(dir.log());
  EXPECT_EQ(l.by_channel.count(kFramesChannel), 0u);
  const auto meta = l.all<hilsim_lcm::run_metadata_t>("HILSIM_RUN").at(0);
  EXPECT_EQ(std::count(meta.channels.begin(), meta.channels.end(), kFramesChannel), 0);
}

TEST(LcmLogger, UnknownChannelInTheConfigIsNamedWithItsPlace) {
  TempDir dir;
  auto sys = two_lags();
  LoggerSettings s = settings(dir);
  s.every = {{"HILSIM_SIGNALS_lag3", 5, "run.yaml:12:7"}};
  try {
    LcmLogger log(sys, two_workers(), {}, s);
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("run.yaml:12:7: 'logging.every.HILSIM_SIGNALS_lag3': no channel called"), std::string::npos) << what;
    EXPECT_NE(what.find("did you mean 'HILSIM_SIGNALS_lag1'"), std::string::npos) << what;
  }
  for (const char* channel : {kEventsChannel, kFramesChannel}) {
    s.every = {{channel, 5, "run.yaml:13:7"}};
    EXPECT_THROW(LcmLogger(sys, two_workers(), {executive::EventCatalog{"can_bridge", {"status"}, {}, {}, {}, {}, true}}, s),
                 config::ConfigError) << channel;
  }
}

TEST(LcmLogger, AnUnwritableLogIsRefusedNamingTheUrl) {
  auto sys = two_lags();
  LoggerSettings s;
  s.url = "file:///nonexistent/folder/run.lcmlog?mode=w";
  try {
    LcmLogger log(sys, two_workers(), {}, s);
    FAIL() << "expected a LoggerError";
  } catch (const LoggerError& e) {
    EXPECT_NE(std::string(e.what()).find("file:///nonexistent/folder/run.lcmlog"), std::string::npos) << e.what();
  }
}

TEST(LcmLogger, UrlIsTheConfigsThenLcmDefaultUrlThenTheRunFolder) {
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(resolve_url("", "/tmp/run"), "file:///tmp/run/run.lcmlog?mode=w");
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7667?ttl=0", 1);
  EXPECT_EQ(resolve_url("", "/tmp/run"), "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(resolve_url("udpm://239.1.2.3:7000", "/tmp/run"), "udpm://239.1.2.3:7000");
  unsetenv("LCM_DEFAULT_URL");
}

}  // namespace
}  // namespace hilsim::logger
