// Events of a run's producers (the CAN bridge; fault insertion next): what
// a log should show beside the periodic signals, and a bus producer's
// frames. A producer describes itself once, before the run (an
// EventCatalog: the names of its event kinds, of what its events are about,
// of their details and of the values each carries), then emits RunEvents that refer to those names by index,
// so a sink (the LCM logger) records any producer's events without knowing
// what produced them.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hilsim::executive {

inline constexpr std::size_t kMaxEventValues = 8;

struct EventCatalog {
  std::string producer;                  // "can_bridge"
  std::vector<std::string> kinds;        // "fault", "status", ...
  std::vector<std::string> subjects;     // what an event is about: "ECU_Airpath", ...
  std::vector<std::int64_t> subject_ids; // beside each subject (a CAN ID), or empty
  std::vector<std::string> details;      // "timeout", "bad checksum", ...
  std::vector<std::string> values;       // the names of each event's values (at most kMaxEventValues)
  bool frames = false;                   // it also hands the sink its bus's frames (EventSink::on_frame)
};

struct RunEvent {
  std::uint16_t kind = 0;     // index into EventCatalog::kinds
  std::int32_t subject = -1;  // index into subjects; -1: none
  std::int32_t detail = -1;   // index into details; -1: none
  std::int64_t step = 0;      // the communication step it happened at
  std::array<double, kMaxEventValues> values{};
};

// A data frame a producer put on its bus or took off it (the CAN bridge's),
// so that a log holds the bus beside the signals: simulated time, exact bytes.
struct BusFrame {
  std::int64_t step = 0;     // the step it was sent at, or counts at
  std::uint32_t id = 0;      // without flags
  bool extended = false;
  bool transmitted = false;  // by the producer; else received
  std::uint8_t length = 0;
  std::array<std::uint8_t, 8> data{};  // 0 past `length`
};

// Receives events (and frames) on the producer's thread: must not block,
// allocate or do I/O (push into a preallocated ring).
class EventSink {
 public:
  virtual ~EventSink() = default;
  // `producer` is the index of the producer's catalog in the list the sink
  // was given before the run.
  virtual void on_event(std::size_t producer, const RunEvent& event) = 0;
  // From a producer whose catalog says `frames`; a sink that keeps no bus ignores them.
  virtual void on_frame(std::size_t /*producer*/, const BusFrame& /*frame*/) {}
};

}  // namespace hilsim::executive
