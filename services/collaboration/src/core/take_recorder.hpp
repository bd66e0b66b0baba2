#pragma once
/// @file take_recorder.hpp
/// A take CSV written as the frames of a live stream arrive (`hrc collab record`): the format that
/// `hrc collab eval`, `hrc collab tasks author` and the mocap replay read (core/take_io.hpp).

#include <cstdint>
#include <optional>
#include <ostream>

#include "core/motion_clip.hpp"

namespace hrc::collaboration {

/// What a recording holds so far.
struct RecordingCounts {
  std::size_t frames{0};        ///< rows written
  std::size_t untracked{0};     ///< of them, written untracked (nine empty cells)
  std::size_t out_of_order{0};  ///< frames dropped: not later than the last one written
  std::size_t lost{0};          ///< frames the tracker numbered but that never came (gaps in frame_seq)
  double duration_s{0.0};       ///< time of the last row
};

class TakeRecorder {
 public:
  /// Writes the header to `out` at once; rows follow as frames are added.
  explicit TakeRecorder(std::ostream& out);

  /// One frame stamped `stamp_s` (seconds on any clock; the take's t is the time since the first
  /// frame added). Non-finite coordinates are written untracked. `seq` is the tracker's frame
  /// number, for the count of lost frames. Returns false, writing nothing, for a frame whose
  /// stamp is not finite or not later than the last one written.
  bool add(double stamp_s, const Vec9& v, std::uint64_t seq);

  const RecordingCounts& counts() const { return counts_; }
  /// False once a write to the stream failed (a full disk): later frames are not written.
  bool good() const { return static_cast<bool>(out_); }

 private:
  std::ostream& out_;
  std::optional<double> first_stamp_, last_stamp_;
  std::optional<std::uint64_t> last_seq_;
  RecordingCounts counts_;
};

}  // namespace hrc::collaboration
