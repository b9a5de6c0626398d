// SPDX-License-Identifier: GPL-3.0-or-later
// A per-element array that is emptied in O(1): every slot carries the stamp of the fill it was
// last written in, and a slot with an older stamp reads as the fill value. For work that
// touches a small part of a large mesh many times (a stroke cut on a million faces): the
// memory is allocated once, each use pays only for what it touches.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace graft {
namespace internal {

template <class T>
class StampedArray {
 public:
  /// Size n, every slot reading `fill`. O(n) (the only O(n) step).
  void resize(std::size_t n, T fill = T{}) {
    // Both built before either is kept: a failed allocation leaves the array as it was.
    std::vector<T> value(n, fill);
    std::vector<std::uint32_t> stamp(n, 0);
    value_.swap(value), stamp_.swap(stamp);
    now_ = 1;
    fill_ = fill;
  }
  /// Every slot reads `fill` again. O(1) (O(n) once in 2^32 calls).
  void clear(T fill = T{}) {
    fill_ = fill;
    if (++now_ == 0) std::fill(stamp_.begin(), stamp_.end(), 0u), now_ = 1;
  }
  /// Sized for n slots and cleared: resize when the size differs, clear otherwise.
  void prepare(std::size_t n, T fill = T{}) {
    if (value_.size() != n)
      resize(n, fill);
    else
      clear(fill);
  }
  std::size_t size() const { return value_.size(); }
  bool written(std::size_t i) const { return stamp_[i] == now_; }
  T operator[](std::size_t i) const { return stamp_[i] == now_ ? value_[i] : fill_; }
  void set(std::size_t i, T v) { stamp_[i] = now_, value_[i] = v; }
  /// The slot, written with the fill value first if it was not yet written.
  T& ref(std::size_t i) {
    if (stamp_[i] != now_) stamp_[i] = now_, value_[i] = fill_;
    return value_[i];
  }

 private:
  std::vector<T> value_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t now_ = 1;
  T fill_{};
};

}  // namespace internal
}  // namespace graft
