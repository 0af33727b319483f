// A wait-free ring of fixed-size records (doubles, the width given at
// construction) between one producer thread and one consumer thread: how a
// worker hands records to a plugin's own thread (the LCM logger's channels,
// the CAN bridge's ticks). All memory is allocated and written at
// construction, so claiming a slot on the real-time path never allocates or
// faults a page; a full ring refuses the record instead of waiting.
// Integers ride in the doubles: exact up to 2^53 (steps, nanoseconds; a
// monotonic time as an offset from the run's start).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace hilsim::executive {

class SpscRing {
 public:
  SpscRing(std::size_t capacity, std::size_t record_size)
      : capacity_(capacity), record_size_(record_size), slots_(capacity * record_size, 0.0) {
    if (capacity == 0 || record_size == 0) throw std::invalid_argument("SpscRing: capacity and record size must be > 0");
  }

  // Producer: the slot for the next record, or an empty span when the ring
  // is full (the caller counts the drop). Fill it, then commit().
  std::span<double> claim() {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= capacity_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= capacity_) return {};
    }
    return {&slots_[(head % capacity_) * record_size_], record_size_};
  }
  void commit() { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  // Consumer: the oldest record, or an empty span when there is none.
  std::span<const double> front() const {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return {};
    return {&slots_[(tail % capacity_) * record_size_], record_size_};
  }
  void pop() { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  // Consumer: the records waiting now.
  std::size_t size() const {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_relaxed));
  }

  std::size_t capacity() const { return capacity_; }
  std::size_t record_size() const { return record_size_; }

 private:
  static constexpr std::size_t kLine = 64;  // x86 cache line: head and tail never share one
  const std::size_t capacity_, record_size_;
  std::vector<double> slots_;
  alignas(kLine) std::atomic<std::uint64_t> head_{0};  // written by the producer
  std::uint64_t tail_cache_ = 0;                       // the producer's last look at tail_
  alignas(kLine) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
};

}  // namespace hilsim::executive
