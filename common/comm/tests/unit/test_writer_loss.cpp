#include <gtest/gtest.h>

#include "../../src/writer_loss.hpp"

namespace {

using hrc::comm::detail::WriterLossTracker;

TEST(WriterLoss, KilledWriterFiresOnLivelinessNotAgainOnUnmatch) {
  WriterLossTracker t;
  EXPECT_EQ(t.on_matched_count(1), 0);
  EXPECT_EQ(t.on_alive_count(1), 0);
  EXPECT_EQ(t.on_alive_count(0), 1);   // lease expired
  EXPECT_EQ(t.on_matched_count(0), 0);  // participant lease, seconds later
}

TEST(WriterLoss, DeletedWriterSeenOnlyAsUnmatchFiresOnce) {
  WriterLossTracker t;
  EXPECT_EQ(t.on_alive_count(1), 0);
  EXPECT_EQ(t.on_matched_count(0), 1);
  EXPECT_EQ(t.on_alive_count(0), 0);
}

TEST(WriterLoss, MatchBeforeLivelinessIsNotALoss) {
  WriterLossTracker t;
  EXPECT_EQ(t.on_matched_count(1), 0);
  EXPECT_EQ(t.on_matched_count(2), 0);
  EXPECT_EQ(t.on_alive_count(2), 0);
  EXPECT_EQ(t.on_alive_count(1), 1);
  EXPECT_EQ(t.on_alive_count(2), 0);  // a restarted writer asserts liveliness
  EXPECT_EQ(t.on_matched_count(1), 1);
}

}  // namespace
