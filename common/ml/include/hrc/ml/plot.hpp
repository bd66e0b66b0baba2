#pragma once
/// @file plot.hpp
/// PNGs through the scripts in tools/plot/ (matplotlib): the confusion matrix and other report plots.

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

/// Runs tools/plot/<script> report_json png with the same interpreters (e.g. "grasp_windows.py").
/// Never throws.
[[nodiscard]] PlotOutcome plot_with_script(const std::string& script, const std::filesystem::path& report_json,
                                           const std::filesystem::path& png);

}  // namespace hrc::ml
