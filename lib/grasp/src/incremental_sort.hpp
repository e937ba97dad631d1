#pragma once
// A sequence sorted on demand: at(i) returns the element a full std::sort with the same
// strict weak order would put at position i, sorting the front in growing slices
// (partial_sort of 64, 128, 256, ... elements) only as far as it is read. For loops that
// usually stop after a few of many candidates (planner.cpp resolves pairs in score order
// until it has enough grasps). With an order that is total on the elements (ties broken by
// an index), the sequence is exactly that of a stable sort.
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace probgrasp::grasp {

template <typename T, typename Less>
class IncrementalSort {
 public:
  IncrementalSort(std::vector<T> items, Less less, size_t first_slice = 64)
      : items_(std::move(items)), less_(std::move(less)), slice_(std::max<size_t>(1, first_slice)) {}

  size_t size() const { return items_.size(); }
  /// The i-th element in sorted order (i < size()); sorts up to i on first access.
  const T& at(size_t i) {
    while (i >= sorted_) {
      const size_t end = std::min(items_.size(), sorted_ + slice_);
      std::partial_sort(items_.begin() + static_cast<std::ptrdiff_t>(sorted_),
                        items_.begin() + static_cast<std::ptrdiff_t>(end), items_.end(), less_);
      sorted_ = end;
      slice_ *= 2;
    }
    return items_[i];
  }
  /// How many leading elements are in their final place (for tests and timing).
  size_t sortedPrefix() const { return sorted_; }

 private:
  std::vector<T> items_;
  Less less_;
  size_t sorted_ = 0, slice_;
};

}  // namespace probgrasp::grasp
