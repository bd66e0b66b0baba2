#pragma once
/// @file report.hpp
/// JSON form of a ClassificationReport, written to a file or printed.

#include <filesystem>
#include <nlohmann/json.hpp>

#include "hrc/ml/metrics.hpp"

namespace hrc::ml {

/// Converts a report to JSON: {"classes", "confusion", "accuracy", "macro": {...},
/// "mean_tp_rate", "per_class": [{name, support, tp, fp, fn, precision, recall, f1,
/// "confidence": {"tp": {n, mean, std}, "fp": ..., "fn": ...}}]}.
[[nodiscard]] nlohmann::json to_json(const ClassificationReport& report);

/// Writes JSON (indented) to a file; throws std::runtime_error naming the file on failure.
void write_json(const std::filesystem::path& file, const nlohmann::json& j);

/// Reads a JSON file; throws std::runtime_error naming the file on failure.
[[nodiscard]] nlohmann::json read_json(const std::filesystem::path& file);

/// Human-readable table of a report (accuracy, per-class P/R/F1, confusion matrix).
[[nodiscard]] std::string to_text(const ClassificationReport& report);

}  // namespace hrc::ml
