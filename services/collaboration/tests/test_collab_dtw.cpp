// DTW (Algorithm 2) against a hand-computed matrix and its path, SPRING against brute force, PCA
// (Algorithm 1) and the consistency-weighted projection.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/dtw.hpp"
#include "core/pca_projection.hpp"
#include "core/spring.hpp"

namespace hc = hrc::collaboration;
using P1 = Eigen::Matrix<double, 1, 1>;

namespace {
std::vector<P1> seq(std::initializer_list<double> v) {
  std::vector<P1> out;
  for (double x : v) out.push_back(P1::Constant(x));
  return out;
}
}  // namespace

TEST(DtwTest, MatchesHandComputedMatrix) {
  // s = [1, 2, 3], t = [1, 3]; local cost |s_i - t_j|.
  const auto d = hc::dtw_matrix(seq({1, 2, 3}), seq({1, 3}));
  ASSERT_EQ(d.rows(), 4);
  ASSERT_EQ(d.cols(), 3);
  EXPECT_EQ(d(0, 0), 0.0);
  EXPECT_TRUE(std::isinf(d(0, 1)) && std::isinf(d(1, 0)));
  const double want[3][2] = {{0, 2}, {1, 1}, {3, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_DOUBLE_EQ(d(i + 1, j + 1), want[i][j]) << i << "," << j;
  EXPECT_DOUBLE_EQ(hc::dtw_distance(seq({1, 2, 3}), seq({1, 3})), 1.0);
}

TEST(DtwTest, IdenticalAndStretchedSequencesHaveZeroDistance) {
  EXPECT_DOUBLE_EQ(hc::dtw_distance(seq({0, 1, 2, 1}), seq({0, 1, 2, 1})), 0.0);
  EXPECT_DOUBLE_EQ(hc::dtw_distance(seq({0, 0, 1, 1, 2, 2}), seq({0, 1, 2})), 0.0);
}

TEST(SpringTest, EqualsBruteForceSubsequenceDtwOnRandomData) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<hc::Vec2> x(40), y(3 + trial % 9);
    for (auto& p : x) p = {n(rng), n(rng)};
    for (auto& p : y) p = {n(rng), n(rng)};
    const auto want = hc::subsequence_dtw_bruteforce(x, y);
    hc::Spring s(y);
    hc::Spring tail(y, 0.3);  // the tail bookkeeping must not change the distance
    for (std::size_t t = 0; t < x.size(); ++t) {
      ASSERT_NEAR(s.push(x[t]), want[t], 1e-9) << "trial " << trial << " t " << t;
      ASSERT_NEAR(tail.push(x[t]), want[t], 1e-9);
      // The reported start reproduces the distance with plain DTW.
      const auto b = static_cast<std::size_t>(s.match_start());
      std::vector<hc::Vec2> sub(x.begin() + static_cast<std::ptrdiff_t>(b), x.begin() + static_cast<std::ptrdiff_t>(t + 1));
      ASSERT_NEAR(hc::dtw_distance(sub, y), want[t], 1e-9);
    }
  }
}

TEST(SpringTest, FindsEmbeddedTemplateWithZeroDistance) {
  std::vector<hc::Vec2> y{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  hc::Spring s(y);
  std::vector<hc::Vec2> stream{{5, 5}, {4, 4}, {0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 1}, {3, 3}};
  double at6 = -1;
  for (std::size_t t = 0; t < stream.size(); ++t) {
    const double d = s.push(stream[t]);
    if (t == 6) { at6 = d; EXPECT_EQ(s.match_start(), 2); }
  }
  EXPECT_DOUBLE_EQ(at6, 0.0);
}

TEST(PcaTest, RecoversKnownCovarianceAxes) {
  hc::Vec9 a = hc::Vec9::Zero(), b = hc::Vec9::Zero();
  a(0) = a(4) = std::sqrt(0.5);
  b(2) = b(7) = std::sqrt(0.5);
  hc::Vec9 mean = hc::Vec9::Constant(0.3);
  Eigen::Matrix<double, 9, Eigen::Dynamic> l(9, 4);
  l.col(0) = mean + 2 * a;
  l.col(1) = mean - 2 * a;
  l.col(2) = mean + b;
  l.col(3) = mean - b;
  const auto pg = hc::pca_project(l);  // V = 8 a a^T + 2 b b^T
  EXPECT_NEAR(pg.projection.eigenvalues(0), 8.0, 1e-9);
  EXPECT_NEAR(pg.projection.eigenvalues(1), 2.0, 1e-9);
  EXPECT_NEAR(std::abs(pg.projection.p.row(0).dot(a)), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(pg.projection.p.row(1).dot(b)), 1.0, 1e-9);
  EXPECT_TRUE(pg.projection.mean.isApprox(mean));
  ASSERT_EQ(pg.curve.size(), 4u);
  EXPECT_NEAR(pg.curve[0].norm(), 2.0, 1e-9);
  EXPECT_NEAR(pg.projection.spread, std::sqrt(10.0 / 4.0), 1e-9);
}

TEST(PcaTest, RejectsEmptyOrOutOfRangeGroup) {
  hc::MotionClip clip;
  EXPECT_EQ(hc::pca_project(clip, 0, 1).error().code, hc::ErrorCode::EmptyClip);
  clip.frames = {{0.0, hc::Vec9::Zero()}, {0.1, hc::Vec9::Ones()}};
  EXPECT_EQ(hc::pca_project(clip, 1, 5).error().code, hc::ErrorCode::OutOfRange);
}

namespace {
// Reference for the slope-constrained SPRING: per start s, a full DTW table over (frame, template
// index, vertical run u <= U), minimised over starts (O(n^2 m U), test only).
std::vector<double> constrained_subsequence_dtw(const std::vector<hc::Vec2>& x, const std::vector<hc::Vec2>& y,
                                                std::size_t U) {
  const std::size_t n = x.size(), m = y.size();
  std::vector<double> out(n, hc::kInf);
  for (std::size_t s = 0; s < n; ++s) {
    // D[i][u] for the current frame; prev for the previous one.
    std::vector<std::vector<double>> prev(m, std::vector<double>(U + 1, hc::kInf)), cur = prev;
    for (std::size_t t = s; t < n; ++t) {
      for (std::size_t i = 0; i < m; ++i) {
        const double c = (x[t] - y[i]).norm();
        double b = hc::kInf;  // diagonal or horizontal into run 0
        if (i == 0 && t == s) b = 0.0;
        if (i > 0 && t > s) for (double v : prev[i - 1]) b = std::min(b, v);
        if (t > s) for (double v : prev[i]) b = std::min(b, v);
        cur[i][0] = b + c;
        for (std::size_t u = 1; u <= U; ++u) cur[i][u] = i > 0 ? cur[i - 1][u - 1] + c : hc::kInf;
      }
      for (double v : cur[m - 1]) out[t] = std::min(out[t], v);
      std::swap(prev, cur);
    }
  }
  return out;
}
}  // namespace

TEST(SpringTest, SlopeConstraintAcceptsTwiceFasterAndRejectsFiveTimesFaster) {
  std::vector<hc::Vec2> y6, y10;
  for (int i = 0; i < 6; ++i) y6.emplace_back(i, 0);
  for (int i = 0; i < 10; ++i) y10.emplace_back(i, 0);
  // 2x faster: frames 1, 3, 5 against 0..5; best alignment pairs (0,1)->1, (2,3)->3, (4,5)->5,
  // cost 1 + 0 + 1 + 0 + 1 + 0 = 3, one vertical step per frame (allowed from max_up_run = 1).
  hc::Spring free6(y6), two6(y6, 0.0, 1), one6(y6, 0.0, 0);
  double d_free = 0, d_two = 0, d_one = 0;
  for (double v : {1.0, 3.0, 5.0}) {
    d_free = free6.push({v, 0});
    d_two = two6.push({v, 0});
    d_one = one6.push({v, 0});
  }
  EXPECT_DOUBLE_EQ(d_free, 3.0);
  EXPECT_DOUBLE_EQ(d_two, 3.0);
  EXPECT_EQ(two6.match_start(), 0);
  EXPECT_TRUE(std::isinf(d_one));  // no vertical steps: 3 frames cannot cover 6 samples
  // 5x faster: frames 2, 7 against 0..9: 0..4 -> 2 and 5..9 -> 7, cost 2+1+0+1+2 twice = 12.
  hc::Spring free10(y10), three10(y10, 0.2, 2), five10(y10, 0.0, 4);
  for (double v : {2.0, 7.0}) { free10.push({v, 0}); three10.push({v, 0}); five10.push({v, 0}); }
  EXPECT_DOUBLE_EQ(free10.distance(), 12.0);
  EXPECT_DOUBLE_EQ(five10.distance(), 12.0);
  EXPECT_TRUE(std::isinf(three10.distance()));  // at most 3 samples per frame: 2 frames cover 6
}

TEST(SpringTest, SlopeConstrainedEqualsBruteForceOnRandomData) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<hc::Vec2> x(25), y(3 + trial % 8);
    for (auto& p : x) p = {n(rng), n(rng)};
    for (auto& p : y) p = {n(rng), n(rng)};
    const auto free = hc::subsequence_dtw_bruteforce(x, y);
    for (std::size_t U : {0u, 1u, 2u, 20u}) {
      const auto want = U >= y.size() ? free : constrained_subsequence_dtw(x, y, U);
      hc::Spring s(y, 0.3, static_cast<int>(U));
      for (std::size_t t = 0; t < x.size(); ++t) {
        const double got = s.push(x[t]);
        if (std::isinf(want[t])) { ASSERT_TRUE(std::isinf(got)) << trial << " U " << U << " t " << t; }
        else { ASSERT_NEAR(got, want[t], 1e-9) << "trial " << trial << " U " << U << " t " << t; }
      }
    }
  }
}

TEST(DtwTest, PathFollowsTheHandComputedMatrix) {
  // The matrix of MatchesHandComputedMatrix: from D(3, 2) = 1 back via D(2, 1) = 1, D(1, 1) = 0.
  const auto path = hc::dtw_path(seq({1, 2, 3}), seq({1, 3}));
  const std::vector<std::pair<std::size_t, std::size_t>> want{{0, 0}, {1, 0}, {2, 1}};
  EXPECT_EQ(path, want);
  EXPECT_TRUE(hc::dtw_path(seq({}), seq({1})).empty());
}

namespace {
// One performance: a circle of radius 0.3 in coordinates 0 and 1, coordinate 2 = side x 0.4 sin,
// coordinate 4 = offset; n frames.
Eigen::Matrix<double, 9, Eigen::Dynamic> performance(int n, double side, double offset) {
  Eigen::Matrix<double, 9, Eigen::Dynamic> m = Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, n);
  for (int i = 0; i < n; ++i) {
    const double ph = 2.0 * M_PI * i / n;
    m(0, i) = 0.3 * std::cos(ph);
    m(1, i) = 0.3 * std::sin(ph);
    m(2, i) = side * 0.4 * std::sin(ph);
    m(4, i) = offset;
  }
  return m;
}
}  // namespace

TEST(ProjectionTest, PerformanceScatterIsHalfTheCovarianceOfAlignedDifferences) {
  // Same motion, offset 0.1 apart in coordinate 4 (orthogonal to the motion): the path is the
  // diagonal and every difference is -0.1 e4, so S_W = 0.01 / 2 e4 e4^T.
  const auto sw = hc::performance_scatter({performance(40, 1, 0.0), performance(40, 1, 0.1)});
  Eigen::Matrix<double, 9, 9> want = Eigen::Matrix<double, 9, 9>::Zero();
  want(4, 4) = 0.005;
  EXPECT_LT((sw - want).norm(), 1e-12) << sw;
  EXPECT_EQ(hc::performance_scatter({performance(40, 1, 0.0)}).norm(), 0.0);
  EXPECT_LT(hc::performance_scatter({performance(40, 1, 0.0), performance(40, 1, 0.0)}).norm(), 1e-15);
}

TEST(ProjectionTest, APriorCovarianceTurnsThePlaneTowardsItsOwnAxes) {
  // One performance: a unit circle in coordinates 0 and 1 (variance 0.5 each over whole turns)
  // and a small wobble in coordinate 2 (amplitude 0.1: variance 0.005), so C = diag(0.5, 0.5,
  // 0.005), trace 1.005. The prior Q = diag(1, 0, 1) is scaled to that trace: 0.5025 on axes 0, 2.
  // Blend (1 - w) C + w Q': w = 0.25 gives diag(0.501, 0.375, 0.129): the circle's plane;
  // w = 0.75 gives diag(0.502, 0.125, 0.378): axes 0 and 2.
  Eigen::Matrix<double, 9, Eigen::Dynamic> m = Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, 80);
  for (int i = 0; i < 80; ++i) {
    const double u = 2.0 * M_PI * i / 40.0;  // two whole turns
    m(0, i) = std::cos(u);
    m(1, i) = std::sin(u);
    m(2, i) = 0.1 * std::sin(2.0 * u);
  }
  Eigen::Matrix<double, 9, 9> q = Eigen::Matrix<double, 9, 9>::Zero();
  q(0, 0) = q(2, 2) = 1.0;
  const auto share = [](const Eigen::Matrix<double, 2, 9>& p, int a, int b) {  // of span(e_a, e_b)
    double s = 0.0;
    for (int r = 0; r < 2; ++r) s += (p(r, a) * p(r, a) + p(r, b) * p(r, b)) / p.row(r).squaredNorm();
    return s / 2.0;
  };
  const auto pca = hc::pca_project_joint({m});
  EXPECT_EQ(hc::pca_project_joint_prior({m}, q, 0.0).projection.p, pca.projection.p);
  EXPECT_EQ(hc::pca_project_joint_prior({m}, Eigen::Matrix<double, 9, 9>::Zero(), 0.5).projection.p, pca.projection.p);
  EXPECT_GT(share(hc::pca_project_joint_prior({m}, q, 0.25).projection.p, 0, 1), 0.999);
  for (double w : {0.75, 1.0}) {
    const auto f = hc::pca_project_joint_prior({m}, q, w);
    EXPECT_GT(share(f.projection.p, 0, 2), 0.999) << w;
    // The mean, the curve and the spread are the performance's own in the new axes: the curve's
    // coordinates are (+-cos, +-0.1 sin 2u), so the spread is sqrt(0.5 + 0.005).
    EXPECT_LT(f.projection.mean.norm(), 1e-12);
    ASSERT_EQ(f.curves.size(), 1u);
    ASSERT_EQ(f.curves[0].size(), 80u);
    for (int i = 0; i < 80; ++i) EXPECT_LT((f.curves[0][static_cast<std::size_t>(i)] - f.projection.project(m.col(i))).norm(), 1e-12);
    EXPECT_NEAR(f.projection.spread, std::sqrt(0.505), 1e-9) << w;
  }
}

TEST(ProjectionTest, ConsistencyDropsTheDirectionThePerformancesDisagreeOn) {
  // Coordinate 2 carries the largest variance (0.08 vs 0.045 per circle axis), but the two
  // performances move it in opposite directions: PCA keeps it, the consistent projection keeps
  // the circle's plane instead.
  const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>> parts{performance(60, 1, 0.0), performance(60, -1, 0.0)};
  const auto pca = hc::pca_project_joint(parts);
  const auto off = hc::pca_project_joint(parts, 0.0);
  EXPECT_EQ(pca.projection.p, off.projection.p);
  const auto in_plane = [](const Eigen::Matrix<double, 2, 9>& p) {
    double s = 0.0;  // the share of each (unit-scaled) axis inside span(e0, e1)
    for (int r = 0; r < 2; ++r) s += p.row(r).head<2>().squaredNorm() / p.row(r).squaredNorm();
    return s / 2.0;
  };
  EXPECT_NEAR(std::abs(pca.projection.p(0, 2)), 1.0, 1e-9);  // largest variance: coordinate 2
  EXPECT_LT(in_plane(pca.projection.p), 0.6);
  const auto cons = hc::pca_project_joint(parts, 1.0);
  EXPECT_GT(in_plane(cons.projection.p), 0.99) << cons.projection.p;
  // The axes are scaled so that the projected variance is PCA's: spread unchanged, in metres.
  EXPECT_NEAR(cons.projection.spread, pca.projection.spread, 1e-9);
  EXPECT_NEAR(cons.projection.eigenvalues.sum(), pca.projection.eigenvalues.sum(), 1e-9);
  ASSERT_EQ(cons.curves.size(), 2u);
  // Both performances project onto the same circle now (up to the common scale).
  for (std::size_t i = 0; i < cons.curves[0].size(); ++i)
    EXPECT_LT((cons.curves[0][i] - cons.curves[1][i]).norm(), 1e-6 * cons.projection.spread) << i;
  // One performance has nothing to compare: plain PCA.
  EXPECT_EQ(hc::pca_project_joint({parts[0]}, 1.0).projection.p, hc::pca_project_joint({parts[0]}).projection.p);
}
