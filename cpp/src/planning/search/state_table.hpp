#pragma once
// Open-addressing hash set of joint states stored in a contiguous pool (private to the planner).
#include <cstdint>
#include <cstring>
#include <vector>

#include "mccd/planning/grid.hpp"

namespace mccd::detail {

class StateTable {
 public:
  explicit StateTable(int width) : width_(width) { slots_.assign(1024, -1); }

  /// Index of the state in `pool` (width cells per state), or -1.
  int find(const Cell* state, const std::vector<Cell>& pool) const {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t s = hash(state) & mask;; s = (s + 1) & mask) {
      const int idx = slots_[s];
      if (idx < 0) return -1;
      if (std::memcmp(pool.data() + static_cast<std::size_t>(idx) * width_, state, bytes()) == 0) return idx;
    }
  }

  /// Records that state `idx` (already appended to `pool`) is present.
  void insert(int idx, const std::vector<Cell>& pool) {
    if (2 * (count_ + 1) > slots_.size()) grow(pool);
    place(idx, pool);
    ++count_;
  }

  std::size_t memory_bytes() const { return slots_.size() * sizeof(int); }
  /// True when the next insert doubles the slot array.
  bool would_grow() const { return 2 * (count_ + 1) > slots_.size(); }

 private:
  std::size_t bytes() const { return static_cast<std::size_t>(width_) * sizeof(Cell); }

  std::uint64_t hash(const Cell* state) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < width_; ++i) {
      h ^= static_cast<std::uint16_t>(state[i]);
      h *= 0xFF51AFD7ED558CCDull;
      h ^= h >> 32;
    }
    return h;
  }

  void place(int idx, const std::vector<Cell>& pool) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t s = hash(pool.data() + static_cast<std::size_t>(idx) * width_) & mask;
    while (slots_[s] >= 0) s = (s + 1) & mask;
    slots_[s] = idx;
  }

  void grow(const std::vector<Cell>& pool) {
    std::vector<int> old;
    old.swap(slots_);
    slots_.assign(old.size() * 2, -1);
    for (int idx : old)
      if (idx >= 0) place(idx, pool);
  }

  int width_;
  std::size_t count_ = 0;
  std::vector<int> slots_;
};

}  // namespace mccd::detail
