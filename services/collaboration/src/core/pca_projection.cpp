#include "core/pca_projection.hpp"

#include "core/dtw.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

namespace hrc::collaboration {

ProjectedGroup pca_project(const Eigen::Matrix<double, 9, Eigen::Dynamic>& l) {
  ProjectedGroup out;
  const auto n = l.cols();
  if (n == 0) return out;
  out.projection.mean = l.rowwise().mean();
  const Eigen::Matrix<double, 9, Eigen::Dynamic> c = l.colwise() - out.projection.mean;
  const Eigen::Matrix<double, 9, 9> v = c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(v);
  // Eigen sorts eigenvalues ascending: the last two columns are the principal axes.
  out.projection.p.row(0) = es.eigenvectors().col(8).transpose();
  out.projection.p.row(1) = es.eigenvectors().col(7).transpose();
  out.projection.eigenvalues = {std::max(0.0, es.eigenvalues()(8)), std::max(0.0, es.eigenvalues()(7))};
  out.projection.spread = std::sqrt(out.projection.eigenvalues.sum() / static_cast<double>(n));
  out.curve.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) out.curve.push_back(out.projection.project(l.col(i)));
  return out;
}

namespace {

std::vector<Vec9> columns(const Eigen::Matrix<double, 9, Eigen::Dynamic>& m) {
  std::vector<Vec9> out(static_cast<std::size_t>(m.cols()));
  for (Eigen::Index i = 0; i < m.cols(); ++i) out[static_cast<std::size_t>(i)] = m.col(i);
  return out;
}

}  // namespace

Eigen::Matrix<double, 9, 9> performance_scatter(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& parts) {
  Eigen::Matrix<double, 9, 9> sw = Eigen::Matrix<double, 9, 9>::Zero();
  std::size_t cells = 0;
  std::vector<std::vector<Vec9>> cols;
  for (const auto& m : parts) cols.push_back(columns(m));
  for (std::size_t a = 0; a < cols.size(); ++a)
    for (std::size_t b = a + 1; b < cols.size(); ++b)
      for (const auto& [i, j] : dtw_path(cols[a], cols[b])) {
        const Vec9 r = cols[a][i] - cols[b][j];
        sw += r * r.transpose();
        ++cells;
      }
  return cells == 0 ? sw : Eigen::Matrix<double, 9, 9>(sw / (2.0 * static_cast<double>(cells)));
}

JointProjection pca_project_joint(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& parts,
                                  double consistency) {
  Eigen::Index total = 0;
  for (const auto& m : parts) total += m.cols();
  Eigen::Matrix<double, 9, Eigen::Dynamic> all(9, total);
  Eigen::Index col = 0;
  for (const auto& m : parts) {
    all.middleCols(col, m.cols()) = m;
    col += m.cols();
  }
  auto fit = pca_project(all);
  if (consistency > 0.0 && parts.size() >= 2 && total > 0) {
    const Eigen::Matrix<double, 9, 9> sw = performance_scatter(parts);
    const Eigen::Matrix<double, 9, Eigen::Dynamic> c = all.colwise() - fit.projection.mean;
    const Eigen::Matrix<double, 9, 9> sb = c * c.transpose() / static_cast<double>(total);
    const double iso = sw.trace() / 9.0;
    // A floor keeps B positive definite when the performances agree exactly in some direction.
    const double floor = 1e-9 * std::max(sb.trace(), 1e-12);
    const Eigen::Matrix<double, 9, 9> b = consistency * sw + ((1.0 - consistency) * iso + floor) *
                                                                 Eigen::Matrix<double, 9, 9>::Identity();
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> ges(sb, b);
    if (ges.info() == Eigen::Success) {
      Eigen::Matrix<double, 2, 9> p;
      p.row(0) = ges.eigenvectors().col(8).transpose();
      p.row(1) = ges.eigenvectors().col(7).transpose();
      const Eigen::Matrix<double, 2, Eigen::Dynamic> y = p * c;
      const double ss = y.squaredNorm(), target = fit.projection.eigenvalues.sum();
      if (ss > 0.0 && target > 0.0) {
        const double scale = std::sqrt(target / ss);
        fit.projection.p = scale * p;
        const Eigen::Matrix<double, 2, Eigen::Dynamic> z = scale * y;
        fit.projection.eigenvalues = {z.row(0).squaredNorm(), z.row(1).squaredNorm()};
        fit.projection.spread = std::sqrt(fit.projection.eigenvalues.sum() / static_cast<double>(total));
        for (Eigen::Index i = 0; i < total; ++i) fit.curve[static_cast<std::size_t>(i)] = z.col(i);
      }
    }
  }
  JointProjection out{fit.projection, {}};
  auto it = fit.curve.begin();
  for (const auto& m : parts) {
    out.curves.emplace_back(it, it + m.cols());
    it += m.cols();
  }
  return out;
}

JointProjection pca_project_joint_prior(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& parts,
                                        const Eigen::Matrix<double, 9, 9>& prior, double w) {
  JointProjection out = pca_project_joint(parts);
  Eigen::Index total = 0;
  for (const auto& m : parts) total += m.cols();
  if (!(w > 0.0) || total == 0 || !(prior.trace() > 0.0)) return out;
  Eigen::Matrix<double, 9, 9> c = Eigen::Matrix<double, 9, 9>::Zero();
  for (const auto& m : parts) {
    const Eigen::Matrix<double, 9, Eigen::Dynamic> d = m.colwise() - out.projection.mean;
    c += d * d.transpose();
  }
  c /= static_cast<double>(total);
  const Eigen::Matrix<double, 9, 9> blend = (1.0 - std::min(w, 1.0)) * c + std::min(w, 1.0) * (c.trace() / prior.trace()) * prior;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(blend);
  PcaProjection& pr = out.projection;
  pr.p.row(0) = es.eigenvectors().col(8).transpose();
  pr.p.row(1) = es.eigenvectors().col(7).transpose();
  double e0 = 0.0, e1 = 0.0;
  out.curves.clear();
  for (const auto& m : parts) {
    std::vector<Vec2> curve;
    for (Eigen::Index i = 0; i < m.cols(); ++i) {
      curve.push_back(pr.project(m.col(i)));
      e0 += curve.back()(0) * curve.back()(0);
      e1 += curve.back()(1) * curve.back()(1);
    }
    out.curves.push_back(std::move(curve));
  }
  pr.eigenvalues = {e0, e1};
  pr.spread = std::sqrt((e0 + e1) / static_cast<double>(total));
  return out;
}

Result<ProjectedGroup> pca_project(const MotionClip& clip, std::size_t begin, std::size_t end) {
  if (clip.empty()) return make_error(ErrorCode::EmptyClip, "cannot project an empty clip");
  if (begin >= end || end > clip.size())
    return make_error(ErrorCode::OutOfRange, "group [" + std::to_string(begin) + ", " +
                                                 std::to_string(end) + ") outside clip of " +
                                                 std::to_string(clip.size()) + " frames");
  return pca_project(to_matrix(clip, begin, end));
}

}  // namespace hrc::collaboration
