// A fixed-capacity FIFO (the instruction FIFO copies of the three chips and the two halves of the
// result FIFOs, paper 3.1). No allocation after construction.
#pragma once

#include <array>
#include <cstddef>

namespace div2a::vp {

template <typename T, int N>
class RingFifo {
 public:
  bool full() const { return count_ == N; }
  bool empty() const { return count_ == 0; }
  int size() const { return count_; }
  void push(const T& v) {  // callers check full() first: the hardware never overwrites
    items_[static_cast<std::size_t>((head_ + count_) % N)] = v;
    ++count_;
  }
  const T& front() const { return items_[static_cast<std::size_t>(head_)]; }
  void pop() {
    if (count_ == 0) return;
    head_ = (head_ + 1) % N;
    --count_;
  }

 private:
  std::array<T, N> items_{};
  int head_ = 0, count_ = 0;
};

}  // namespace div2a::vp
