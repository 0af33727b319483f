#include "hilsim/logger/lcm_logger.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>

#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/executive/spsc_ring.hpp"
#include "hilsim_lcm/can_frame_t.hpp"
#include "hilsim_lcm/run_event_t.hpp"
#include "hilsim_lcm/log_summary_t.hpp"
#include "hilsim_lcm/model_message_t.hpp"
#include "hilsim_lcm/partition_signals_t.hpp"
#include "hilsim_lcm/run_metadata_t.hpp"
#include "hilsim_lcm/signal_catalog_t.hpp"
#include "hilsim_lcm/step_timing_t.hpp"

namespace hilsim::logger {

namespace {

constexpr const char* kRunChannel = "HILSIM_RUN";
constexpr const char* kCatalogChannel = "HILSIM_CATALOG";
constexpr const char* kSummaryChannel = "HILSIM_SUMMARY";

// A ring record is [seq, step, payload...]; the payload per kind:
//   signals: the partition's outputs y_k
//   timing:  wake latency, execution, turnaround (ns), overrun, then each
//            of the worker's partitions' execution (ns)
//   events:  producer, kind, subject, detail (indices into the producer's
//            catalog, -1: none), then its values
//   frames:  id, flags (extended, transmitted), length, data bytes 0..3
//            and 4..7 (little-endian uint32s: exact in a double)
constexpr std::size_t kHeader = 2;
constexpr std::size_t kTimingFixed = 4;
constexpr std::size_t kEventFixed = 4;
constexpr std::size_t kFramePayload = 5;
constexpr int kExtended = 1, kTransmitted = 2;  // the flags' bits

double bytes_as_double(const std::uint8_t* b) {
  return static_cast<double>(std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 |
                             std::uint32_t{b[3]} << 24);
}

void double_as_bytes(double v, std::uint8_t* b) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[i] = static_cast<std::uint8_t>(u >> (8 * i));
}

std::int64_t as_int(double v) { return static_cast<std::int64_t>(v); }

}  // namespace

struct LcmLogger::Channel {
  enum class Kind { signals, timing, events, frames } kind;
  std::string name;
  std::size_t index;  // partition or worker
  long every;
  executive::SpscRing ring;
  std::uint64_t offered = 0, dropped = 0;    // the producer's
  std::uint64_t published = 0, failed = 0;   // the logger thread's
  std::uint64_t max_fill = 0;                // most records found waiting
  // The message, reused from record to record.
  hilsim_lcm::partition_signals_t signals{};
  hilsim_lcm::step_timing_t timing{};
  hilsim_lcm::run_event_t event{};
  hilsim_lcm::can_frame_t frame{};

  Channel(Kind k, std::string n, std::size_t i, long e, std::size_t capacity, std::size_t payload)
      : kind(k), name(std::move(n)), index(i), every(e), ring(capacity, kHeader + payload) {}
};

std::string signals_channel(const std::string& partition) { return "HILSIM_SIGNALS_" + partition; }
std::string timing_channel(std::size_t worker) { return "HILSIM_TIMING_W" + std::to_string(worker); }

std::string resolve_url(const std::string& configured, const std::string& output_dir) {
  if (!configured.empty()) return configured;
  if (const char* env = std::getenv("LCM_DEFAULT_URL"); env && *env) return env;
  return "file://" + std::filesystem::absolute(std::filesystem::path(output_dir) / "run.lcmlog").string() +
         "?mode=w";
}

std::uint64_t LoggerStats::dropped() const {
  std::uint64_t n = 0;
  for (const auto& c : channels) n += c.dropped;
  return n;
}

LcmLogger::LcmLogger(const executive::CoupledSystem& system, const std::vector<executive::WorkerSetup>& workers,
                     std::vector<executive::EventCatalog> producers, LoggerSettings settings)
    : system_(system), workers_(workers), settings_(std::move(settings)), producers_(std::move(producers)) {
  const std::size_t cap = settings_.ring_capacity;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < system_.num_partitions(); ++i)
    names.push_back(signals_channel(system_.partition_name(i)));
  for (std::size_t w = 0; w < workers_.size(); ++w) names.push_back(timing_channel(w));

  auto every_of = [&](const std::string& name) {
    long every = settings_.every_n_steps;
    for (const ChannelEvery& e : settings_.every)
      if (e.channel == name) every = e.every_n_steps;
    return every;
  };
  for (const ChannelEvery& e : settings_.every) {
    if (std::find(names.begin(), names.end(), e.channel) != names.end()) continue;
    if (e.channel == kEventsChannel || e.channel == kFramesChannel || e.channel == kMessagesChannel)
      throw config::ConfigError(e.where + ": 'logging.every." + e.channel +
                                "': events, frames and messages are logged as they happen, not decimated");
    throw config::ConfigError(e.where + ": 'logging.every." + e.channel + "': no channel called '" + e.channel +
                              "'" + did_you_mean(e.channel, names) + "; this run has " +
                              config::join(names));
  }
  for (std::size_t i = 0; i < system_.num_partitions(); ++i)
    channels_.push_back(std::make_unique<Channel>(Channel::Kind::signals, names[i], i, every_of(names[i]), cap,
                                                  system_.partition_system(i).num_outputs()));
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    const std::string& name = names[system_.num_partitions() + w];
    channels_.push_back(std::make_unique<Channel>(Channel::Kind::timing, name, w, every_of(name), cap,
                                                  kTimingFixed + workers_[w].partitions.size()));
  }
  if (!producers_.empty()) {
    channels_.push_back(std::make_unique<Channel>(Channel::Kind::events, kEventsChannel, 0, 1, cap,
                                                  kEventFixed + executive::kMaxEventValues));
    events_channel_ = channels_.back().get();
  }
  if (std::any_of(producers_.begin(), producers_.end(), [](const executive::EventCatalog& c) { return c.frames; })) {
    channels_.push_back(
        std::make_unique<Channel>(Channel::Kind::frames, kFramesChannel, 0, 1, cap, kFramePayload));
    frames_channel_ = channels_.back().get();
  }
  for (std::size_t i = 0; i < system_.num_partitions(); ++i) {
    std::vector<const models::Subsystem*> parts;
    system_.partition_system(i).parts(parts);
    for (const models::Subsystem* p : parts)
      if (const models::MessageLog* log = p->message_log())
        message_sources_.push_back({system_.partition_name(i), std::string(p->name()), log});
  }

  lcm_ = std::make_unique<lcm::LCM>(settings_.url);
  if (!lcm_->good())
    throw LoggerError("LCM cannot open '" + settings_.url +
                      "' (for a file:// URL: is its folder writable? set logging.url or LCM_DEFAULT_URL)");
  stats_.url = settings_.url;
  stats_.ring_capacity = cap;
  stats_.drain_period_s = settings_.drain_period_s;
}

LcmLogger::~LcmLogger() {
  if (thread_.joinable()) stop(0);
}

template <class Fill>
void LcmLogger::offer(Channel& c, std::int64_t k, Fill&& fill) {
  if (k % c.every != 0) return;
  const std::uint64_t seq = c.offered++;
  const std::span<double> slot = c.ring.claim();
  if (slot.empty()) {
    ++c.dropped;
    return;
  }
  slot[0] = static_cast<double>(seq);
  slot[1] = static_cast<double>(k);
  fill(slot.subspan(kHeader));
  c.ring.commit();
}

void LcmLogger::on_partitions_stepped(std::size_t w, std::int64_t k, const executive::CoupledSystem& system) {
  for (std::size_t i : workers_[w].partitions)
    offer(*channels_[i], k, [&](std::span<double> out) {
      const std::span<const double> y = system.outputs(i, k);
      std::copy(y.begin(), y.end(), out.begin());
    });
}

void LcmLogger::on_step_timed(std::size_t w, std::int64_t k, const executive::StepRecord& r) {
  offer(*channels_[system_.num_partitions() + w], k, [&](std::span<double> out) {
    out[0] = static_cast<double>(r.wake_latency_ns);
    out[1] = static_cast<double>(r.execution_ns);
    out[2] = static_cast<double>(r.turnaround_ns);
    out[3] = r.overrun ? 1.0 : 0.0;
    std::transform(r.partition_execution_ns.begin(), r.partition_execution_ns.end(), out.begin() + kTimingFixed,
                   [](std::int64_t ns) { return static_cast<double>(ns); });
  });
}

void LcmLogger::on_event(std::size_t producer, const executive::RunEvent& e) {
  if (!events_channel_) return;
  offer(*events_channel_, e.step, [&](std::span<double> out) {
    out[0] = static_cast<double>(producer);
    out[1] = static_cast<double>(e.kind);
    out[2] = static_cast<double>(e.subject);
    out[3] = static_cast<double>(e.detail);
    std::copy(e.values.begin(), e.values.end(), out.begin() + kEventFixed);
  });
}

void LcmLogger::on_frame(std::size_t, const executive::BusFrame& f) {
  if (!frames_channel_) return;
  offer(*frames_channel_, f.step, [&](std::span<double> out) {
    out[0] = static_cast<double>(f.id);
    out[1] = static_cast<double>((f.extended ? kExtended : 0) | (f.transmitted ? kTransmitted : 0));
    out[2] = static_cast<double>(f.length);
    out[3] = bytes_as_double(f.data.data());
    out[4] = bytes_as_double(f.data.data() + 4);
  });
}

void LcmLogger::start(const executive::RunDescription& run) {
  hilsim_lcm::run_metadata_t meta{};
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  meta.start_utime = static_cast<std::int64_t>(now.tv_sec) * 1'000'000 + now.tv_nsec / 1000;
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  meta.hilsim_version = run.hilsim_version;
  meta.config_file = run.config_file;
  meta.host = host;
  meta.model = run.model;
  meta.layout = run.layout;
  meta.coupling = executive::to_string(system_.coupling());
  meta.mode = run.mode;
  meta.realtime_factor = run.realtime_factor;
  meta.communication_step_s = system_.communication_step_s();
  meta.steps = run.steps;
  meta.num_partitions = static_cast<std::int16_t>(system_.num_partitions());
  meta.partition_worker.resize(system_.num_partitions());
  for (std::size_t i = 0; i < system_.num_partitions(); ++i) meta.partitions.push_back(system_.partition_name(i));
  meta.num_workers = static_cast<std::int16_t>(workers_.size());
  for (std::size_t w = 0; w < workers_.size(); ++w) {
    meta.worker_cpu.push_back(static_cast<std::int16_t>(workers_[w].rt.core));
    for (std::size_t i : workers_[w].partitions) meta.partition_worker[i] = static_cast<std::int16_t>(w);
  }
  for (const auto& c : channels_) {
    meta.channels.push_back(c->name);
    meta.every_n_steps.push_back(static_cast<std::int32_t>(c->every));
  }
  if (!message_sources_.empty()) meta.channels.push_back(kMessagesChannel), meta.every_n_steps.push_back(1);
  meta.num_channels = static_cast<std::int16_t>(meta.channels.size());
  meta.ring_capacity = static_cast<std::int32_t>(settings_.ring_capacity);
  lcm_->publish(kRunChannel, &meta);

  for (const auto& c : channels_) {
    if (c->kind != Channel::Kind::signals) continue;
    hilsim_lcm::signal_catalog_t cat{};
    cat.channel = c->name;
    cat.partition = system_.partition_name(c->index);
    cat.every_n_steps = static_cast<std::int32_t>(c->every);
    for (const models::Port& p : system_.partition_system(c->index).outputs()) {
      cat.names.push_back(p.name);
      cat.units.push_back(p.unit);
    }
    cat.num_signals = static_cast<std::int32_t>(cat.names.size());
    lcm_->publish(kCatalogChannel, &cat);
  }

  thread_ = std::thread([this] {
    stats_.thread = executive::make_current_thread_realtime(settings_.thread);
    const auto period = std::chrono::duration<double>(settings_.drain_period_s);
    std::unique_lock<std::mutex> lock(wake_mutex_);  // only this thread and stop() take it
    while (!wake_.wait_for(lock, period, [this] { return stopping_; })) drain_all();
  });
}

void LcmLogger::drain_all() {
  for (auto& c : channels_) drain(*c);
  drain_messages();
}

void LcmLogger::drain_messages() {
  hilsim_lcm::model_message_t msg{};
  for (MessageSource& src : message_sources_) {
    const std::size_t published = src.log->published();
    messages_.max_fill = std::max<std::uint64_t>(messages_.max_fill, published - src.next);
    for (; src.next < published; ++src.next) {
      const models::MessageLog::Message& m = (*src.log)[src.next];
      msg.seq = static_cast<std::int64_t>(messages_.published + messages_.failed);
      msg.t_s = m.t_s;
      msg.partition = src.partition;
      msg.part = src.part;
      msg.status = models::MessageLog::status_name(m.status);
      msg.category = m.category;
      msg.text = m.text;
      ++(publish(kMessagesChannel, msg) == 0 ? messages_.published : messages_.failed);
    }
  }
}

void LcmLogger::drain(Channel& c) {
  const double h = system_.communication_step_s();
  c.max_fill = std::max<std::uint64_t>(c.max_fill, c.ring.size());
  for (std::span<const double> r = c.ring.front(); !r.empty(); c.ring.pop(), r = c.ring.front()) {
    const std::int64_t seq = as_int(r[0]), k = as_int(r[1]);
    const std::span<const double> p = r.subspan(kHeader);
    int rc = 0;
    switch (c.kind) {
      case Channel::Kind::signals:
        c.signals.seq = seq;
        c.signals.step = k;
        c.signals.t_s = static_cast<double>(k) * h;
        c.signals.values.assign(p.begin(), p.end());
        c.signals.num_values = static_cast<std::int32_t>(p.size());
        rc = publish(c.name, c.signals);
        break;
      case Channel::Kind::timing:
        c.timing.seq = seq;
        c.timing.step = k;
        c.timing.t_s = static_cast<double>(k) * h;
        c.timing.worker = static_cast<std::int16_t>(c.index);
        c.timing.wake_latency_ns = as_int(p[0]);
        c.timing.execution_ns = as_int(p[1]);
        c.timing.turnaround_ns = as_int(p[2]);
        c.timing.overrun = p[3] != 0.0;
        c.timing.partition_execution_ns.assign(p.size() - kTimingFixed, 0);
        std::transform(p.begin() + kTimingFixed, p.end(), c.timing.partition_execution_ns.begin(), as_int);
        c.timing.num_partitions = static_cast<std::int16_t>(p.size() - kTimingFixed);
        rc = publish(c.name, c.timing);
        break;
      case Channel::Kind::events: {
        const executive::EventCatalog& cat = producers_.at(static_cast<std::size_t>(as_int(p[0])));
        // An index the producer's catalog does not have reads as none.
        auto name = [](const std::vector<std::string>& names, std::int64_t i) {
          return i >= 0 && static_cast<std::size_t>(i) < names.size() ? names[static_cast<std::size_t>(i)] : std::string();
        };
        const std::int64_t subject = as_int(p[2]);
        c.event.seq = seq;
        c.event.step = k;
        c.event.t_s = static_cast<double>(k) * h;
        c.event.producer = cat.producer;
        c.event.kind = name(cat.kinds, as_int(p[1]));
        c.event.subject = name(cat.subjects, subject);
        c.event.subject_id = subject >= 0 && static_cast<std::size_t>(subject) < cat.subject_ids.size()
                                 ? cat.subject_ids[static_cast<std::size_t>(subject)]
                                 : 0;
        c.event.detail = name(cat.details, as_int(p[3]));
        const std::size_t n = std::min(cat.values.size(), executive::kMaxEventValues);
        c.event.num_values = static_cast<std::int16_t>(n);
        c.event.value_names.assign(cat.values.begin(), cat.values.begin() + static_cast<std::ptrdiff_t>(n));
        c.event.values.assign(p.begin() + kEventFixed, p.begin() + static_cast<std::ptrdiff_t>(kEventFixed + n));
        rc = publish(c.name, c.event);
        break;
      }
      case Channel::Kind::frames: {
        const auto flags = static_cast<int>(p[1]);
        c.frame.seq = seq;
        c.frame.step = k;
        c.frame.t_s = static_cast<double>(k) * h;
        c.frame.id = static_cast<std::int32_t>(p[0]);
        c.frame.extended = (flags & kExtended) != 0;
        c.frame.transmitted = (flags & kTransmitted) != 0;
        c.frame.length = static_cast<std::int8_t>(p[2]);
        double_as_bytes(p[3], c.frame.data);
        double_as_bytes(p[4], c.frame.data + 4);
        rc = publish(c.name, c.frame);
        break;
      }
    }
    ++(rc == 0 ? c.published : c.failed);
  }
}

template <class Message>
int LcmLogger::publish(const std::string& channel, const Message& msg) {
  // Encoded into one buffer reused for every message (LCM's publish(msg)
  // would allocate one per message).
  const auto size = static_cast<std::size_t>(msg.getEncodedSize());
  if (encoded_.size() < size) encoded_.resize(size);
  if (msg.encode(encoded_.data(), 0, static_cast<int>(size)) < 0) return -1;
  return lcm_->publish(channel, encoded_.data(), static_cast<unsigned>(size));
}

void LcmLogger::stop(std::int64_t steps_done) {
  if (!lcm_) return;
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  drain_all();  // what the last steps (and the bridge's last events) offered

  hilsim_lcm::log_summary_t summary{};
  summary.steps_done = steps_done;
  stats_.channels.clear();
  for (const auto& c : channels_)
    stats_.channels.push_back({c->name, c->every, c->offered, c->dropped, c->published, c->failed, c->max_fill});
  if (!message_sources_.empty()) {
    // What the parts offered and their logs could not keep.
    messages_.offered = messages_.dropped = 0;
    for (const MessageSource& src : message_sources_)
      messages_.offered += src.log->offered(), messages_.dropped += src.log->dropped();
    stats_.channels.push_back(messages_);
  }
  for (const ChannelStats& c : stats_.channels) {
    summary.channels.push_back(c.name);
    summary.offered.push_back(static_cast<std::int64_t>(c.offered));
    summary.published.push_back(static_cast<std::int64_t>(c.published));
    summary.dropped.push_back(static_cast<std::int64_t>(c.dropped));
    summary.failed.push_back(static_cast<std::int64_t>(c.failed));
  }
  summary.num_channels = static_cast<std::int16_t>(summary.channels.size());
  lcm_->publish(kSummaryChannel, &summary);
  lcm_.reset();  // closes (and flushes) a log file before the report names it
}

}  // namespace hilsim::logger
