#pragma once
// A bounded FIFO with drop-oldest for expendable items: when a push would exceed the item or
// byte limit, the oldest expendable item (a state-stream sample, of which a newer one is
// coming) is dropped first; only if none is left is the oldest item of any kind dropped. So a
// slow consumer sees the latest state and still gets every event (goal states, plans) unless
// events alone overflow the bound. Not thread-safe: the owner serializes access.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <utility>

namespace pivot::console {

template <class T>
class BoundedQueue {
 public:
  /// `max_items` >= 1; `max_bytes` 0 means no byte limit.
  BoundedQueue(size_t max_items, size_t max_bytes) : max_items_(max_items < 1 ? 1 : max_items), max_bytes_(max_bytes) {}

  /// Appends `item` of `bytes` size; returns how many queued items were dropped to make room.
  /// An item larger than max_bytes on its own is still queued (alone), never split.
  size_t Push(T item, size_t bytes, bool expendable) {
    size_t dropped = 0;
    while (!items_.empty() && (items_.size() + 1 > max_items_ ||
                               (max_bytes_ > 0 && bytes_ + bytes > max_bytes_))) {
      DropOne();
      ++dropped;
    }
    items_.push_back(Entry{std::move(item), bytes, expendable});
    bytes_ += bytes;
    dropped_ += dropped;
    return dropped;
  }

  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  size_t bytes() const { return bytes_; }
  /// Items dropped since construction.
  uint64_t dropped() const { return dropped_; }

  /// Removes and returns the oldest item. Precondition: !empty().
  T Pop() {
    Entry e = std::move(items_.front());
    items_.pop_front();
    bytes_ -= e.bytes;
    return std::move(e.item);
  }

  /// Moves every item out, oldest first, leaving the queue empty.
  std::deque<T> TakeAll() {
    std::deque<T> out;
    while (!items_.empty()) out.push_back(Pop());
    return out;
  }

 private:
  struct Entry {
    T item;
    size_t bytes;
    bool expendable;
  };
  void DropOne() {
    for (auto it = items_.begin(); it != items_.end(); ++it) {
      if (it->expendable) {
        bytes_ -= it->bytes;
        items_.erase(it);
        return;
      }
    }
    bytes_ -= items_.front().bytes;
    items_.pop_front();
  }

  size_t max_items_;
  size_t max_bytes_;
  std::deque<Entry> items_;
  size_t bytes_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace pivot::console
