// An in-memory CanPort for firmware tests and host simulation: frames injected
// by the test come out of receive(), transmitted frames queue up for the test
// to take. Fixed capacities, no heap, no OS: it has no clock, so receive()
// never waits (an empty queue is kTimeout at once) and timestamps are the
// injected ones.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sideslip/hal/can_frame.hpp"
#include "sideslip/hal/can_port.hpp"

namespace sideslip::hal {

template <std::size_t RxCapacity, std::size_t TxCapacity>
class MemoryCanPort : public CanPort<MemoryCanPort<RxCapacity, TxCapacity>> {
  static_assert(RxCapacity > 0 && TxCapacity > 0, "capacities must be positive");

 public:
  MemoryCanPort() { status_.state = CanBusState::kErrorActive; }

  // Test side: a frame "arrives". kCapacityExceeded (and rx_dropped + 1) when
  // the receive queue is full, as a full socket buffer would drop it.
  CanStatus inject(const TimedCanFrame& frame) {
    if (rx_count_ == RxCapacity) {
      ++status_.rx_dropped;
      return CanStatus::kCapacityExceeded;
    }
    rx_[(rx_head_ + rx_count_) % RxCapacity] = frame;
    ++rx_count_;
    return CanStatus::kOk;
  }
  // Test side: takes the oldest transmitted frame; false when none is queued.
  bool take_transmitted(CanFrame& out) {
    if (tx_count_ == 0) return false;
    out = tx_[tx_head_];
    tx_head_ = (tx_head_ + 1) % TxCapacity;
    --tx_count_;
    return true;
  }
  std::size_t transmitted_count() const { return tx_count_; }
  // Test side: e.g. kBusOff or kInterfaceLost (then transmit/receive report it).
  void set_bus_state(CanBusState state) { status_.state = state; }

  CanReceiveResult receive_impl(TimedCanFrame* frames, std::size_t capacity,
                                std::int32_t timeout_ms) {
    if (frames == nullptr || capacity == 0 || timeout_ms < 0) {
      return {CanStatus::kInvalidArgument, 0};
    }
    if (status_.state == CanBusState::kInterfaceLost) return {CanStatus::kInterfaceLost, 0};
    std::size_t n = 0;
    while (n < capacity && rx_count_ > 0) {
      frames[n++] = rx_[rx_head_];
      rx_head_ = (rx_head_ + 1) % RxCapacity;
      --rx_count_;
    }
    return {n > 0 ? CanStatus::kOk : CanStatus::kTimeout, n};
  }
  CanStatus transmit_impl(const CanFrame& frame) {
    if (!can_frame_valid(frame)) return CanStatus::kInvalidArgument;
    if (status_.state == CanBusState::kInterfaceLost) return CanStatus::kInterfaceLost;
    if (tx_count_ == TxCapacity) {
      ++status_.tx_would_block;
      return CanStatus::kWouldBlock;
    }
    tx_[(tx_head_ + tx_count_) % TxCapacity] = frame;
    ++tx_count_;
    return CanStatus::kOk;
  }
  CanBusStatus bus_status_impl() const { return status_; }

 private:
  TimedCanFrame rx_[RxCapacity]{};
  CanFrame tx_[TxCapacity]{};
  std::size_t rx_head_{0};
  std::size_t rx_count_{0};
  std::size_t tx_head_{0};
  std::size_t tx_count_{0};
  CanBusStatus status_{};
};

}  // namespace sideslip::hal
