#pragma once
/// @file dtw.hpp
/// Algorithm 2 of GhostAR (full DTW distance matrix) and brute-force subsequence DTW (reference).
///
/// @par External documentation
/// H. Sakoe, S. Chiba, "Dynamic programming algorithm optimization for spoken word recognition",
/// IEEE TASSP 26(1), 1978, doi:10.1109/TASSP.1978.1163055. GhostAR (UIST 2019) Alg. 2.

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

namespace hrc::collaboration {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Full (n+1) x (m+1) DTW matrix with D[0][0] = 0 and infinite borders (Algorithm 2).
/// D(i, j) is the DTW distance between s[1..i] and t[1..j] with Euclidean local cost.
template <class P>
Eigen::MatrixXd dtw_matrix(const std::vector<P>& s, const std::vector<P>& t) {
  const auto n = static_cast<Eigen::Index>(s.size());
  const auto m = static_cast<Eigen::Index>(t.size());
  Eigen::MatrixXd d = Eigen::MatrixXd::Constant(n + 1, m + 1, kInf);
  d(0, 0) = 0.0;
  for (Eigen::Index i = 1; i <= n; ++i)
    for (Eigen::Index j = 1; j <= m; ++j)
      d(i, j) = (s[static_cast<std::size_t>(i - 1)] - t[static_cast<std::size_t>(j - 1)]).norm() +
                std::min({d(i - 1, j), d(i - 1, j - 1), d(i, j - 1)});
  return d;
}

/// Optimal warping path of dtw_matrix() as 0-based (i, j) index pairs from (0, 0) to (n-1, m-1),
/// backtracked with ties broken diagonal, then s-step, then t-step. Empty if either is empty.
template <class P>
std::vector<std::pair<std::size_t, std::size_t>> dtw_path(const std::vector<P>& s, const std::vector<P>& t) {
  std::vector<std::pair<std::size_t, std::size_t>> path;
  if (s.empty() || t.empty()) return path;
  const Eigen::MatrixXd d = dtw_matrix(s, t);
  Eigen::Index i = static_cast<Eigen::Index>(s.size()), j = static_cast<Eigen::Index>(t.size());
  while (i > 0 && j > 0) {
    path.emplace_back(static_cast<std::size_t>(i - 1), static_cast<std::size_t>(j - 1));
    const double diag = d(i - 1, j - 1), up = d(i - 1, j), left = d(i, j - 1);
    if (diag <= up && diag <= left) { --i; --j; }
    else if (up <= left) { --i; }
    else { --j; }
  }
  std::reverse(path.begin(), path.end());
  return path;
}

/// DTW distance <s, t> = D[n][m], computed with two rows (O(m) memory).
template <class P>
double dtw_distance(const P* s, std::size_t n, const P* t, std::size_t m, std::vector<double>& prev,
                    std::vector<double>& cur) {
  prev.assign(m + 1, kInf);
  cur.assign(m + 1, kInf);
  prev[0] = 0.0;
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = kInf;
    for (std::size_t j = 1; j <= m; ++j)
      cur[j] = (s[i - 1] - t[j - 1]).norm() + std::min({prev[j], prev[j - 1], cur[j - 1]});
    std::swap(prev, cur);
  }
  return prev[m];
}

template <class P>
double dtw_distance(const std::vector<P>& s, const std::vector<P>& t) {
  std::vector<double> a;
  std::vector<double> b;
  return dtw_distance(s.data(), s.size(), t.data(), t.size(), a, b);
}

/// DTW distance of dtw_distance() (same recurrence and tie order: diagonal, then s-step, then
/// t-step) that also follows the optimal path's cells with t index >= tail_begin (0-based):
/// *tail_mean = their mean local cost (0 if the path has none). Two rows, O(m) memory.
template <class P>
double dtw_distance_tail(const P* s, std::size_t n, const P* t, std::size_t m, std::size_t tail_begin,
                         double* tail_mean) {
  struct Cell { double d, tc, tn; };
  std::vector<Cell> prev(m + 1, Cell{kInf, 0.0, 0.0}), cur(m + 1, Cell{kInf, 0.0, 0.0});
  prev[0].d = 0.0;
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = Cell{kInf, 0.0, 0.0};
    for (std::size_t j = 1; j <= m; ++j) {
      const Cell* best = &prev[j - 1];
      if (prev[j].d < best->d) best = &prev[j];
      if (cur[j - 1].d < best->d) best = &cur[j - 1];
      const double local = (s[i - 1] - t[j - 1]).norm();
      const bool tail = j - 1 >= tail_begin;
      cur[j] = Cell{local + best->d, best->tc + (tail ? local : 0.0), best->tn + (tail ? 1.0 : 0.0)};
    }
    std::swap(prev, cur);
  }
  if (tail_mean) *tail_mean = prev[m].tn > 0.0 ? prev[m].tc / prev[m].tn : 0.0;
  return prev[m].d;
}

/// Reference subsequence DTW: for every end e of x, min over starts b <= e of <x[b..e], y>.
/// O(T^2 m); used only to check the streaming implementation.
template <class P>
std::vector<double> subsequence_dtw_bruteforce(const std::vector<P>& x, const std::vector<P>& y) {
  std::vector<double> best(x.size(), kInf);
  std::vector<double> a;
  std::vector<double> b;
  for (std::size_t e = 0; e < x.size(); ++e)
    for (std::size_t s = 0; s <= e; ++s)
      best[e] = std::min(best[e], dtw_distance(x.data() + s, e - s + 1, y.data(), y.size(), a, b));
  return best;
}

}  // namespace hrc::collaboration
