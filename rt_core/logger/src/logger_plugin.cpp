#include <iomanip>

#include "hilsim/config/run_config.hpp"
#include "hilsim/logger/logger_plugin.hpp"

namespace hilsim::logger {

namespace {

using nlohmann::json;

json logging_json(const LoggerStats& l) {
  json channels = json::array();
  for (const auto& c : l.channels)
    channels.push_back({{"channel", c.name}, {"every_n_steps", c.every_n_steps}, {"offered", c.offered},
                        {"published", c.published}, {"dropped", c.dropped}, {"failed", c.failed},
                        {"max_fill", c.max_fill}});
  return {{"url", l.url},
          {"ring_capacity", l.ring_capacity},
          {"drain_period_s", l.drain_period_s},
          {"dropped", l.dropped()},
          {"channels", channels},
          {"thread", executive::to_json(l.thread)}};
}

void print_logging(std::ostream& out, const LoggerStats& l) {
  out << "LCM log on " << l.url << " (ring " << l.ring_capacity << " records, drained every "
      << std::fixed << std::setprecision(1) << l.drain_period_s * 1e3 << " ms, logger " << l.thread.policy << "):\n";
  out << "  " << std::left << std::setw(28) << "channel" << std::right << std::setw(7) << "every" << std::setw(11)
      << "offered" << std::setw(11) << "published" << std::setw(10) << "dropped" << std::setw(9) << "failed"
      << std::setw(10) << "max fill" << "\n";
  for (const auto& c : l.channels)
    out << "  " << std::left << std::setw(28) << c.name << std::right << std::setw(7) << c.every_n_steps
        << std::setw(11) << c.offered << std::setw(11) << c.published << std::setw(10) << c.dropped << std::setw(9)
        << c.failed << std::setw(10) << c.max_fill << "\n";
  if (l.dropped())
    out << "  " << l.dropped() << " records dropped by full rings: raise logging.ring_capacity, lower "
        << "logging.drain_period_s, or decimate with logging.every\n";
  for (const auto& warn : l.thread.warnings) out << "  warning: " << warn << "\n";
}

const config::KeyTable kLogging{"logging", {
    config::boolean("enabled", true, "write the LCM log"),
    config::text("url", "", "where the log goes (`udpm://...` for multicast)")
        .defaults_to("`$LCM_DEFAULT_URL` or `file://<output_dir>/run.lcmlog?mode=w`"),
    config::integer("ring_capacity", 8192, 1, 1 << 24,
                    "records per ring (one per partition, per worker, one for events and one for CAN frames: at "
                    "the default drain period it holds far more than a saturated 1 Mbit/s bus sends); a full ring "
                    "drops and counts"),
    config::number("drain_period_s", 0.01, 1e-4, 10.0, "how often the logger thread empties the rings (wall clock)"),
    config::integer("every_n_steps", 1, 1, 1'000'000'000, "every channel's decimation: one record every N steps"),
    config::other("every.<channel>", "integer", "`every_n_steps`",
                  "one channel's decimation (`logging.every.HILSIM_SIGNALS_airpath: 10`); the channel must exist "
                  "(HILSIM_EVENTS and HILSIM_CAN are never decimated)"),
    config::integer("cpu", -1, -1, 4095, "CPU of the logger thread; -1 leaves it unpinned"),
    config::integer("priority", 0, 0, 99, "SCHED_FIFO priority of the logger thread (0: SCHED_OTHER)"),
}};

}  // namespace

void LoggerPlugin::describe(std::ostream& out) const { out << "  LCM log on " << logger_->stats().url << "\n"; }

json LoggerPlugin::report() const { return logging_json(logger_->stats()); }

void LoggerPlugin::print_summary(std::ostream& out) const { print_logging(out, logger_->stats()); }

const config::KeyTable& LoggerSetup::keys() const { return kLogging; }

void LoggerSetup::read(config::Section& s, const config::RunConfig& run) {
  settings_ = {};
  enabled_ = s.boolean("enabled");
  settings_.url = resolve_url(s.text("url"), run.output_dir);
  settings_.ring_capacity = static_cast<std::size_t>(s.integer("ring_capacity"));
  settings_.drain_period_s = s.number("drain_period_s");
  settings_.every_n_steps = s.integer("every_n_steps");
  settings_.thread.core = static_cast<int>(s.integer("cpu"));
  settings_.thread.priority = static_cast<int>(s.integer("priority"));
  config::Section every = s.section("every");
  // The channel names are checked by the logger, which knows them.
  for (const auto& kv : every.node()) {
    const std::string channel = kv.first.as<std::string>();
    settings_.every.push_back(
        {channel, every.integer(channel.c_str(), std::nullopt, 1, 1'000'000'000), every.where(channel.c_str())});
  }
  every.finish();
}

std::unique_ptr<executive::RunPlugin> LoggerSetup::build(const config::BuildContext& c) const {
  if (!enabled_) return nullptr;
  try {
    return std::make_unique<LoggerPlugin>(
        std::make_unique<LcmLogger>(c.system, c.run.executive.workers, c.catalogs, settings_));
  } catch (const LoggerError& e) {
    throw LoggerError("logging is enabled (logging.enabled in " + c.run.file + ") but " + e.what());
  }
}

std::unique_ptr<config::PluginSetup> plugin_setup() { return std::make_unique<LoggerSetup>(); }

}  // namespace hilsim::logger
