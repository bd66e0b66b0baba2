// Smoke test on the real MSRC-12 head+hands data (skipped if the shared data is absent).
#include <gtest/gtest.h>

#include <filesystem>

#include "core/msrc12.hpp"

namespace hc = hrc::collaboration;

TEST(Msrc12Test, SmokeOnePersonOneGesture) {
  const std::filesystem::path dir = std::filesystem::path(HRC_SHARED_DATA_DIR) / "msrc12-head-hands";
  if (!std::filesystem::exists(dir / "sequences.csv")) GTEST_SKIP() << "no data at " << dir;
  auto seqs = hc::load_msrc12(dir);
  ASSERT_TRUE(seqs) << seqs.error().message;
  EXPECT_GT(seqs->size(), 400u);
  const hc::Msrc12Sequence* a = nullptr;
  const hc::Msrc12Sequence* b = nullptr;
  for (const auto& s : *seqs) {
    if (s.gesture != 1 || s.person != "06") continue;
    (a ? b : a) = &s;
  }
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->clip.rate_hz, 30.0, 1e-9);
  EXPECT_GE(a->action_points.size(), 5u);
  hc::Msrc12Protocol p;
  p.trigger.a = 1.0;
  p.trigger.confirm_s = 0.2;
  auto r = hc::evaluate_msrc12_pair(*a, *b, p);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GE(static_cast<double>(r->matched), 0.5 * static_cast<double>(r->action_points));
  EXPECT_FALSE(r->progress_errors.empty());
}
