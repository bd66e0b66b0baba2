#pragma once
/// @file msrc12_report.hpp
/// eval-msrc12's report blocks: the metrics of a set of pair results, where the misses come from,
/// the tuning score and the protocol's parameters as JSON.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/msrc12.hpp"

namespace hrc::collaboration::cli {

/// Triggers (one to one within window_s, and the paper's counting), progress and update cost.
nlohmann::json summarize_msrc(const std::vector<Msrc12PairResult>& rs, double window_s);
/// Where misses and false detections come from (see the definition in msrc12_report.cpp).
nlohmann::json diagnostics(const std::vector<Msrc12PairResult>& rs, double window_s);
/// msrc12_trigger_score of a summarize_msrc() block: what the tuner maximises on train.
double score(const nlohmann::json& summary);
nlohmann::json protocol_json(const Msrc12Protocol& p);
/// Held-out progress error by actual progress 1..100 %: mean signed and mean absolute (%).
nlohmann::json progress_by_actual(const std::vector<Msrc12PairResult>& rs);

}  // namespace hrc::collaboration::cli
