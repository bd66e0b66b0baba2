#pragma once
// Internal: one "writer lost" signal from two vendor statuses. A killed writer shows up first as a
// liveliness change (alive count drops at the lease) and much later as an unmatch (participant lease);
// a cleanly deleted Fast DDS writer sometimes shows up only as an unmatch. The tracker fires once per
// lost writer, whichever status reports it first.
#include <cstdint>
#include <mutex>

namespace hrc::comm::detail {

class WriterLossTracker {
 public:
  /// A liveliness status: returns how many writers were lost (0 if none).
  std::int32_t on_alive_count(std::int32_t alive) {
    std::lock_guard<std::mutex> lock(m_);
    const std::int32_t lost = alive < tracked_ ? tracked_ - alive : 0;
    tracked_ = alive;
    return lost;
  }
  /// A matched status: writers unmatched while still counted alive are lost.
  std::int32_t on_matched_count(std::int32_t matched) {
    std::lock_guard<std::mutex> lock(m_);
    if (matched >= tracked_) return 0;
    const std::int32_t lost = tracked_ - matched;
    tracked_ = matched;
    return lost;
  }

 private:
  std::mutex m_;
  std::int32_t tracked_{0};  ///< writers believed alive
};

}  // namespace hrc::comm::detail
