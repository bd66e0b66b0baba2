#include "core/pca_projection.hpp"

#include <Eigen/Eigenvalues>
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

JointProjection pca_project_joint(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& parts) {
  Eigen::Index total = 0;
  for (const auto& m : parts) total += m.cols();
  Eigen::Matrix<double, 9, Eigen::Dynamic> all(9, total);
  Eigen::Index col = 0;
  for (const auto& m : parts) {
    all.middleCols(col, m.cols()) = m;
    col += m.cols();
  }
  auto fit = pca_project(all);
  JointProjection out{fit.projection, {}};
  auto it = fit.curve.begin();
  for (const auto& m : parts) {
    out.curves.emplace_back(it, it + m.cols());
    it += m.cols();
  }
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
