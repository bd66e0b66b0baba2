#pragma once
/// @file plot.hpp
/// Confusion-matrix PNG through tools/plot/confusion_matrix.py (matplotlib).

#include <filesystem>
#include <string>

namespace hrc::ml {

/// Result of a plot attempt: a missing Python/matplotlib is a warning, not an error.
struct PlotOutcome {
  bool written{false};
  std::string message;  ///< why no PNG was written (empty on success)
};

/// Renders report_json (written by write_json(to_json(...))) to png. Tries $HRC_PYTHON, python3
/// and /usr/bin/python3 in turn. Never throws.
[[nodiscard]] PlotOutcome plot_confusion_matrix(const std::filesystem::path& report_json,
                                                const std::filesystem::path& png);

}  // namespace hrc::ml
