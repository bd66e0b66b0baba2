#pragma once
/// @file recording_draft.hpp
/// A human demonstration still being recorded, as the service keeps it in its store every few
/// seconds, so that a crash in the middle of a recording does not lose what was performed.

#include <string>
#include <vector>

#include "core/motion_clip.hpp"
#include "core/result.hpp"

namespace hrc::collaboration {

struct RecordingDraft {
  std::string task;                 ///< the name given to `record`
  std::vector<std::string> robots;  ///< its robot collaborators
  MotionClip frames;                ///< the frames as recorded (not resampled)
};

/// JSON `{"task": ..., "robots": [...], "frames": [[t, head_x, ..., right_z], ...]}`.
std::string draft_to_json(const RecordingDraft& draft);
/// Errors name the field: a draft that does not parse is reported, never half applied.
Result<RecordingDraft> draft_from_json(const std::string& text);

}  // namespace hrc::collaboration
