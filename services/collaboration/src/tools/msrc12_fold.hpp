#pragma once
/// @file msrc12_fold.hpp
/// One fold of eval-msrc12: split the persons, tune on the train half if asked, score both halves.

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/msrc12.hpp"
#include "core/result.hpp"
#include "learned/motion_embedding.hpp"
#include "tools/cli_common.hpp"

namespace hrc::collaboration::cli {

/// A fold's report (params, tuning log, train / test summaries, diagnostics, pairs), its pair
/// results and the protocol it chose.
struct FoldRun {
  nlohmann::json report;
  std::vector<Msrc12PairResult> train, test;
  Msrc12Protocol protocol;
};

/// Persons alternately train and test in sorted order; the train_parity-th ones (0 or 1) train.
/// With --tune, every parameter named on the command line's --tune-* options is chosen on the
/// train pairs only; then both halves are scored with the chosen protocol. With embed, a
/// MotionEmbedding is trained on the train persons' sequences first and becomes the protocol's
/// trigger map (for tuning and scoring alike); with adapt, each authoring sequence gets a copy
/// adapted to its authored repetitions (MotionEmbedding::adapted).
Result<FoldRun> evaluate_fold(const Args& a, const std::filesystem::path& dir, const std::vector<Msrc12Sequence>& seqs,
                              Msrc12Protocol proto, std::size_t train_parity, double max_pairs,
                              const std::optional<EmbeddingConfig>& embed = std::nullopt,
                              const std::optional<EmbeddingAdaptConfig>& adapt = std::nullopt);

}  // namespace hrc::collaboration::cli
