#pragma once
/// @file take_io.hpp
/// Takes on disk: motion CSV (t,head_x..right_z) and labels JSON ({"groups":[...]}).

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/motion_clip.hpp"
#include "core/task_sequence.hpp"

namespace hrc::collaboration {

/// A labelled group of a take (times in seconds of the take's clock).
struct LabelGroup {
  std::string name;
  GroupType type{GroupType::Trigger};
  double start{0.0};
  double end{0.0};
  /// Optional exact progress knots (t, progress); when empty, progress is linear in time.
  std::vector<std::pair<double, double>> knots;
  /// Ground-truth progress at time t in [start, end].
  double progress_at(double t) const;
};

struct Labels {
  std::vector<LabelGroup> groups;
};

/// A recorded take: motion plus its labels.
struct Take {
  std::string name;
  MotionClip clip;
  Labels labels;
};

/// Header line of take CSV files.
inline constexpr const char* kTakeCsvHeader =
    "t,head_x,head_y,head_z,left_x,left_y,left_z,right_x,right_y,right_z";

/// Parses a take CSV. Errors name the line and field. rate_hz of the result is estimated.
Result<MotionClip> parse_take_csv(const std::string& text, const std::string& source = "<string>");
Result<MotionClip> read_take_csv(const std::filesystem::path& file);
std::string format_take_csv(const MotionClip& clip);
/// One row of a take CSV, with its newline; an untracked frame has nine empty cells.
std::string format_take_row(const MotionFrame& frame);

/// Parses labels JSON. Errors name the field (groups[i].start ...) and the allowed range.
/// If clip_duration is given, times must lie inside [0, clip_duration + 0.5].
Result<Labels> parse_labels_json(const std::string& text, const std::string& source = "<string>",
                                 std::optional<std::pair<double, double>> clip_span = std::nullopt);
Result<Labels> read_labels_json(const std::filesystem::path& file,
                                std::optional<std::pair<double, double>> clip_span = std::nullopt);
std::string format_labels_json(const Labels& labels);

Result<std::string> read_text_file(const std::filesystem::path& file);
Status write_text_file(const std::filesystem::path& file, const std::string& text);

/// Reads CSV + labels and checks labels against the clip span.
Result<Take> read_take(const std::filesystem::path& csv, const std::filesystem::path& labels);
Status write_take(const Take& take, const std::filesystem::path& dir);

/// Builds a TaskSequence for `robot` from labels (times -> frame indices of the clip).
Result<TaskSequence> sequence_from_labels(const MotionClip& clip, const Labels& labels,
                                          const std::string& robot = "robot");

}  // namespace hrc::collaboration
