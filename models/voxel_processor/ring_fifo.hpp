// A bounded FIFO (the instruction FIFO copies of the three chips and the two halves of the
// result FIFOs, paper 3.1): storage for N entries, of which the first capacity() are used (a
// scenario may choose a depth up to N). No allocation after construction.
#pragma once

#include <array>
#include <cstddef>

namespace div2a::vp {

template <typename T, int N>
class RingFifo {
 public:
  void set_capacity(int c) { capacity_ = c < 1 ? 1 : c > N ? N : c; }
  int capacity() const { return capacity_; }
  bool full() const { return count_ == capacity_; }
  bool empty() const { return count_ == 0; }
  int size() const { return count_; }
  // Callers check full() first; a write into a full FIFO is ignored, as the full flag blocks the
  // hardware's write (only a chip whose copy an upset has put out of step can try it).
  void push(const T& v) {
    if (count_ == capacity_) return;
    items_[static_cast<std::size_t>(wrap(head_ + count_))] = v;
    ++count_;
  }
  const T& front() const { return items_[static_cast<std::size_t>(head_)]; }
  const T& back() const { return items_[static_cast<std::size_t>(wrap(head_ + count_ - 1))]; }
  void pop() {
    if (count_ == 0) return;
    head_ = wrap(head_ + 1);
    --count_;
  }

 private:
  int wrap(int i) const { return i >= capacity_ ? i - capacity_ : i; }  // i < 2 capacity: no division

  std::array<T, N> items_{};
  int capacity_ = N, head_ = 0, count_ = 0;
};

}  // namespace div2a::vp
