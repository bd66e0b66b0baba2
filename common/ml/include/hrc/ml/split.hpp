#pragma once
/// @file split.hpp
/// Train/test split helpers: stratified by label, or by group (user, session).

#include <cstdint>
#include <string>
#include <vector>

namespace hrc::ml {

/// Index sets of a split.
struct Split {
  std::vector<std::size_t> train;
  std::vector<std::size_t> test;
};

/// Stratified random split: for every label, round(test_fraction * count) samples go to the test
/// set (chosen with a seeded shuffle). Indices in each set are sorted.
[[nodiscard]] Split stratified_split(const std::vector<std::size_t>& labels, double test_fraction,
                                     std::uint64_t seed);

/// Group split: samples whose group is in test_groups go to the test set, the others to train.
[[nodiscard]] Split group_split(const std::vector<std::string>& groups,
                                const std::vector<std::string>& test_groups);

}  // namespace hrc::ml
