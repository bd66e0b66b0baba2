#include <gtest/gtest.h>

#include <algorithm>

#include "hrc/ml/split.hpp"

TEST(StratifiedSplitTest, KeepsClassProportionsAndPartitions) {
  std::vector<std::size_t> labels;
  for (int i = 0; i < 100; ++i) labels.push_back(0);
  for (int i = 0; i < 50; ++i) labels.push_back(1);
  const auto s = hrc::ml::stratified_split(labels, 0.2, 7);
  EXPECT_EQ(s.test.size(), 30u);
  EXPECT_EQ(s.train.size(), 120u);
  const auto ones = std::count_if(s.test.begin(), s.test.end(), [&](auto i) { return labels[i] == 1; });
  EXPECT_EQ(ones, 10);
  std::vector<std::size_t> all = s.train;
  all.insert(all.end(), s.test.begin(), s.test.end());
  std::sort(all.begin(), all.end());
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i], i);
}

TEST(StratifiedSplitTest, SeedIsDeterministic) {
  std::vector<std::size_t> labels(40, 0);
  EXPECT_EQ(hrc::ml::stratified_split(labels, 0.25, 3).test, hrc::ml::stratified_split(labels, 0.25, 3).test);
}

TEST(GroupSplitTest, ByUser) {
  const std::vector<std::string> groups{"Mar", "Ru", "P", "Ru", "Maf"};
  const auto s = hrc::ml::group_split(groups, {"Ru", "Maf"});
  EXPECT_EQ(s.train, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(s.test, (std::vector<std::size_t>{1, 3, 4}));
}
