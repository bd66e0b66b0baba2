#pragma once
/// @file status.hpp
/// Vendor-neutral communication statuses. Both backends report "writer gone" the same way:
/// LivelinessStatus with alive_delta < 0 (see ../shared/DDS-INTEROP.md §2 for why not instance state).
#include <array>
#include <cstdint>
#include <functional>

namespace hrc::comm {

/// Globally unique id of a remote or local endpoint (RTPS GUID).
using Guid = std::array<std::uint8_t, 16>;

/// Information that comes with each received sample.
struct SampleInfo {
  std::int64_t source_timestamp_ns{0};  ///< writer's clock, ns since the epoch
  Guid publication{};                    ///< the writer that sent it
};

/// Matched readers (for a publisher) or writers (for a subscriber).
struct MatchedStatus {
  std::int32_t current_count{0};
  std::int32_t current_count_change{0};
};

/// Liveliness of the writers a subscriber is matched with.
struct LivelinessStatus {
  std::int32_t alive_count{0};
  std::int32_t not_alive_count{0};
  std::int32_t alive_count_change{0};
  std::int32_t not_alive_count_change{0};
  /// The writer this change is about, as SampleInfo::publication names it for its samples (all
  /// zero if the vendor did not say).
  Guid last_publication{};
};

/// A requested deadline was missed.
struct DeadlineStatus {
  std::int32_t total_count{0};
  std::int32_t total_count_change{0};
};

/// Callbacks for a publisher. They run on a vendor thread: keep them short and non-throwing.
struct PublisherListener {
  std::function<void(const MatchedStatus&)> on_matched;
};

/// Callbacks for a subscriber. They run on a vendor thread: keep them short and non-throwing.
struct SubscriberListener {
  std::function<void(const MatchedStatus&)> on_matched;
  std::function<void(const LivelinessStatus&)> on_liveliness_changed;
  std::function<void(const DeadlineStatus&)> on_deadline_missed;
  /// A writer the reader knew alive is gone: killed or hung (its liveliness lease expired), or deleted
  /// (unmatched while alive). Fires once per writer on both vendors, whichever status comes first.
  std::function<void(const LivelinessStatus&)> on_writer_lost;
};

}  // namespace hrc::comm
