// The inter-partition log over LCM, kept off the real-time path.
//
// As the executive's StepProbe, each worker copies the outputs y_k of the
// partitions it runs, and its own timing of step k, into rings of which it
// is the only producer (one per partition, one per worker); an event
// producer (the CAN bridge's I/O thread) does the same with its events,
// which the logger records in the producer's own names (EventCatalog)
// without knowing what produced them, and with its bus's frames. Decimation happens
// there: a channel set to every N steps offers a record when k % N == 0,
// numbered seq = k / N, so a reader sees any lost record as a gap. A full
// ring refuses the record and counts it; nothing waits. One logger thread
// wakes every drain period, empties the rings in order and publishes each
// record as an LCM message (types in rt_core/logger/types/*.lcm), on the
// LCM URL of the run: by default LCM's file provider writing run.lcmlog
// into the run folder, udpm:// (or anything LCM takes) on request.
//
// Channels: HILSIM_RUN (run_metadata_t, first), HILSIM_CATALOG
// (signal_catalog_t, one per partition), HILSIM_SIGNALS_<partition>
// (partition_signals_t), HILSIM_TIMING_W<worker> (step_timing_t),
// HILSIM_EVENTS (run_event_t, runs with an event producer), HILSIM_CAN
// (can_frame_t, runs with a producer of frames), HILSIM_MESSAGES
// (model_message_t, runs with a part that has a message log: an FMU's
// messages, read from its log by the logger thread), HILSIM_SUMMARY
// (log_summary_t, last).
#pragma once

#include <condition_variable>
#include <mutex>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hilsim/executive/coupling.hpp"
#include "hilsim/executive/executive.hpp"
#include "hilsim/executive/rt_thread.hpp"
#include "hilsim/executive/run_events.hpp"
#include "hilsim/executive/run_plugin.hpp"

namespace lcm {
class LCM;
}

namespace hilsim::logger {

// LCM cannot be opened on the URL (bad URL, unwritable log file).
class LoggerError : public executive::EnvironmentError {
 public:
  using executive::EnvironmentError::EnvironmentError;
};

// logging.every.<channel>: one record every N steps on that channel.
struct ChannelEvery {
  std::string channel;
  long every_n_steps = 1;
  std::string where;  // "file:line:col" of the key, for the logger's errors
};

struct LoggerSettings {
  std::string url;                   // resolve_url() gives the default
  std::size_t ring_capacity = 8192;  // records per ring
  double drain_period_s = 0.01;      // wall clock
  long every_n_steps = 1;            // every channel's default decimation
  std::vector<ChannelEvery> every;  // per-channel overrides
  executive::RtRequest thread{-1, 0, false};
};

// The URL a run logs to: `configured` if not empty, else $LCM_DEFAULT_URL
// if set, else the file provider writing <output_dir>/run.lcmlog.
std::string resolve_url(const std::string& configured, const std::string& output_dir);

struct ChannelStats {
  std::string name;
  long every_n_steps = 1;
  std::uint64_t offered = 0;    // records the producer tried to push
  std::uint64_t dropped = 0;    // refused by a full ring
  std::uint64_t published = 0;  // handed to LCM
  std::uint64_t failed = 0;     // LCM refused them
  std::uint64_t max_fill = 0;   // most records the logger found waiting in its ring
};

struct LoggerStats {
  std::string url;
  std::size_t ring_capacity = 0;
  double drain_period_s = 0.0;
  std::vector<ChannelStats> channels;
  executive::RtObtained thread;
  std::uint64_t dropped() const;
};

// The channel names of a run, in log order (without HILSIM_RUN, _CATALOG
// and _SUMMARY): what logging.every may name.
std::string signals_channel(const std::string& partition);
std::string timing_channel(std::size_t worker);
inline constexpr const char* kEventsChannel = "HILSIM_EVENTS";
inline constexpr const char* kFramesChannel = "HILSIM_CAN";
inline constexpr const char* kMessagesChannel = "HILSIM_MESSAGES";

class LcmLogger final : public executive::StepProbe, public executive::EventSink {
 public:
  // Sizes every ring now. `producers`: the catalogs of the run's event
  // producers (on_event's `producer` indexes them); none, no events
  // channel. Throws config::ConfigError for a logging.every entry that
  // names no channel, and LoggerError when LCM cannot open the URL.
  LcmLogger(const executive::CoupledSystem& system, const std::vector<executive::WorkerSetup>& workers,
            std::vector<executive::EventCatalog> producers, LoggerSettings settings);
  ~LcmLogger() override;
  LcmLogger(const LcmLogger&) = delete;
  LcmLogger& operator=(const LcmLogger&) = delete;

  // Publishes the run metadata and the catalogs, then starts the logger
  // thread.
  void start(const executive::RunDescription& run);
  // Drains what is left, publishes the summary, joins the thread; stats()
  // is complete afterwards.
  void stop(std::int64_t steps_done);

  void on_partitions_stepped(std::size_t w, std::int64_t k, const executive::CoupledSystem& system) override;
  void on_step_timed(std::size_t w, std::int64_t k, const executive::StepRecord& record) override;
  void on_event(std::size_t producer, const executive::RunEvent& event) override;
  void on_frame(std::size_t producer, const executive::BusFrame& frame) override;

  const LoggerStats& stats() const { return stats_; }

 private:
  struct Channel;
  // A part's message log and how far the logger has published it.
  struct MessageSource {
    std::string partition, part;
    const models::MessageLog* log;
    std::size_t next = 0;
  };
  void drain_all();
  void drain(Channel& c);
  void drain_messages();
  // Decimates, claims, fills (the callback) and counts: the one push path.
  template <class Fill>
  void offer(Channel& c, std::int64_t k, Fill&& fill);
  template <class Message>
  int publish(const std::string& channel, const Message& msg);

  const executive::CoupledSystem& system_;
  std::vector<executive::WorkerSetup> workers_;
  LoggerSettings settings_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::vector<std::uint8_t> encoded_;  // the logger thread's encode buffer
  std::vector<std::unique_ptr<Channel>> channels_;  // partitions, workers, events, frames
  std::vector<executive::EventCatalog> producers_;
  Channel* events_channel_ = nullptr;               // null without producers
  Channel* frames_channel_ = nullptr;               // null without a producer of frames
  std::vector<MessageSource> message_sources_;      // none, no messages channel
  ChannelStats messages_{kMessagesChannel};         // the logger thread's counts
  // Wakes the logger thread early to stop; the workers never touch it.
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
  LoggerStats stats_;
};

}  // namespace hilsim::logger
