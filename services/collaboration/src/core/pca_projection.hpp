#pragma once
/// @file pca_projection.hpp
/// Algorithm 1 of GhostAR: project a 9-D group curve onto its two principal axes.
///
/// @par External documentation
/// P. Cao et al., "GhostAR: A Time-space Editor for Embodied Authoring of Human-Robot
/// Collaborative Task with Augmented Reality", UIST 2019, doi:10.1145/3332165.3347902 (Alg. 1).

#include <Eigen/Core>
#include <vector>

#include "core/motion_clip.hpp"

namespace hrc::collaboration {

/// Projection P (2 x 9) and mean of a group; project(v) = P (v - mean).
struct PcaProjection {
  Eigen::Matrix<double, 2, 9> p{Eigen::Matrix<double, 2, 9>::Zero()};
  Vec9 mean{Vec9::Zero()};
  Eigen::Vector2d eigenvalues{Eigen::Vector2d::Zero()};  ///< two largest, descending

  Vec2 project(const Vec9& v) const { return p * (v - mean); }
  /// RMS spread of the projected curve: sqrt((lambda1 + lambda2) / n) of the group it was fitted on.
  double spread{0.0};
};

/// Fits the projection on frames [begin, end) of the clip and returns the projected curve.
/// The paper's line 2 divides the sum by 9n; we use the per-coordinate mean (the usual PCA),
/// which is what centring the covariance needs.
struct ProjectedGroup {
  PcaProjection projection;
  std::vector<Vec2> curve;
};
Result<ProjectedGroup> pca_project(const MotionClip& clip, std::size_t begin, std::size_t end);

/// Same on a 9 x n matrix (one frame per column).
ProjectedGroup pca_project(const Eigen::Matrix<double, 9, Eigen::Dynamic>& l);

/// Several performances of one group (9 x n_k matrices): one PCA fitted on all of them together,
/// and each projected curve separately, in order (the multi-template trigger detector).
struct JointProjection {
  PcaProjection projection;
  std::vector<std::vector<Vec2>> curves;
};
/// consistency w in (0, 1] (beyond the paper; needs >= 2 parts, else plain PCA): instead of the
/// directions of largest variance, the two that maximise the group's variance relative to how the
/// performances differ from one another (a Fisher-style ratio, generalised eigenproblem
/// S_B v = lambda B v): S_B is the covariance of all frames, S_W the covariance of the differences of
/// DTW-aligned frames of every pair of performances (halved: one performance's share), and
/// B = w S_W + (1 - w) (tr S_W / 9) I, so w = 0 is PCA. Directions in which the user's own
/// repetitions disagree count less. The axes are scaled together so that the projected variance
/// equals PCA's two largest eigenvalues (spread stays in metres).
JointProjection pca_project_joint(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& parts,
                                  double consistency = 0.0);

/// The joint projection with its axes taken from a blend of covariances (beyond the paper): the
/// parts' own covariance C (about their mean) and a prior covariance Q, e.g. other persons'
/// performances of the gesture, scaled to the same trace: (1 - w) C + w (tr C / tr Q) Q. The mean,
/// the curves, the eigenvalues and the spread are the parts' own in those axes. w = 0 (or a Q of
/// zero trace) is pca_project_joint(parts).
JointProjection pca_project_joint_prior(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& parts,
                                        const Eigen::Matrix<double, 9, 9>& prior, double w);

/// Covariance of one performance's deviation from another (S_W above): the mean outer product of
/// the differences along the optimal 9-D DTW path of every pair, halved. Zero with < 2 parts.
Eigen::Matrix<double, 9, 9> performance_scatter(const std::vector<Eigen::Matrix<double, 9, Eigen::Dynamic>>& parts);

}  // namespace hrc::collaboration
