// An in-memory serial link for tests: two byte queues, one per direction. Each end satisfies
// hal::SerialPort (reads never wait: the other end writes in the same thread). Shows that any type
// with the concept's two calls plugs into the driver and the simulated motor controller.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <span>

#include <ibvs/hal/io_status.hpp>
#include <ibvs/hal/serial_port.hpp>

namespace ibvs::test {

class MemoryPort {
 public:
  MemoryPort(std::shared_ptr<std::deque<std::uint8_t>> in,
             std::shared_ptr<std::deque<std::uint8_t>> out)
      : in_(std::move(in)), out_(std::move(out)) {}

  hal::IoResult write(std::span<const std::uint8_t> bytes, std::chrono::nanoseconds) {
    if (closed_) return {hal::IoStatus::disconnected, 0};
    out_->insert(out_->end(), bytes.begin(), bytes.end());
    return {hal::IoStatus::ok, bytes.size()};
  }
  hal::IoResult read(std::span<std::uint8_t> buffer, std::chrono::nanoseconds) {
    if (closed_) return {hal::IoStatus::disconnected, 0};
    std::size_t n = 0;
    while (n < buffer.size() && !in_->empty()) {
      buffer[n++] = in_->front();
      in_->pop_front();
    }
    return {n ? hal::IoStatus::ok : hal::IoStatus::timeout, n};
  }
  void close() { closed_ = true; }
  std::deque<std::uint8_t>& outgoing() { return *out_; }

 private:
  std::shared_ptr<std::deque<std::uint8_t>> in_, out_;
  bool closed_ = false;
};

/// Two connected ends.
struct MemoryLink {
  std::shared_ptr<std::deque<std::uint8_t>> a_to_b = std::make_shared<std::deque<std::uint8_t>>();
  std::shared_ptr<std::deque<std::uint8_t>> b_to_a = std::make_shared<std::deque<std::uint8_t>>();
  MemoryPort a{b_to_a, a_to_b};
  MemoryPort b{a_to_b, b_to_a};
};

static_assert(hal::SerialPort<MemoryPort>);

}  // namespace ibvs::test
