#include "hrc/ml/split.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

namespace hrc::ml {

Split stratified_split(const std::vector<std::size_t>& labels, double test_fraction,
                       std::uint64_t seed) {
  std::map<std::size_t, std::vector<std::size_t>> by_label;
  for (std::size_t i = 0; i < labels.size(); ++i) by_label[labels[i]].push_back(i);
  std::mt19937_64 rng(seed);
  Split s;
  for (auto& [label, idx] : by_label) {
    std::shuffle(idx.begin(), idx.end(), rng);
    const auto n_test = static_cast<std::size_t>(std::lround(test_fraction * static_cast<double>(idx.size())));
    s.test.insert(s.test.end(), idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(n_test));
    s.train.insert(s.train.end(), idx.begin() + static_cast<std::ptrdiff_t>(n_test), idx.end());
  }
  std::sort(s.train.begin(), s.train.end());
  std::sort(s.test.begin(), s.test.end());
  return s;
}

Split group_split(const std::vector<std::string>& groups, const std::vector<std::string>& test_groups) {
  Split s;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const bool is_test = std::find(test_groups.begin(), test_groups.end(), groups[i]) != test_groups.end();
    (is_test ? s.test : s.train).push_back(i);
  }
  return s;
}

}  // namespace hrc::ml
