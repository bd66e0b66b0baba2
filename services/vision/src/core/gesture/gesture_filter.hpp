#pragma once
/// @file gesture_filter.hpp
/// Confusion-matrix-weighted, linearly time-weighted filter over the last N classifications.
///
/// @par External documentation
/// Baptista et al., "Human-robot collaborative manufacturing cell with learning-based interaction
/// abilities", Robotics 13(7):107, 2024, doi:10.3390/robotics13070107, §3.1, Algorithm 1.

#include <cstddef>
#include <deque>
#include <vector>

namespace hrc::vision {

/// Column-normalises a confusion matrix of counts [truth][prediction]: cm[i][j] = P(truth i | pred j).
[[nodiscard]] std::vector<std::vector<double>> column_normalise(const std::vector<std::vector<std::size_t>>& counts);

/// Algorithm 1 of the paper, run for every new frame classification.
class GestureFilter {
 public:
  /// @param cm column-normalised confusion matrix [truth][prediction] (K x K)
  /// @param n  buffer length N; @param w_min weight of the oldest classification (the newest ~1)
  GestureFilter(std::vector<std::vector<double>> cm, std::size_t n, double w_min);

  /// Adds a frame classification (class index) and returns classesProb (size K).
  std::vector<double> push(std::size_t cls);
  /// Arg-max of the last classesProb (or none_class before the first push).
  [[nodiscard]] std::size_t decision() const { return decision_; }
  void reset();

  /// classesProb for a given buffer (oldest first), exactly as Algorithm 1.
  [[nodiscard]] static std::vector<double> class_probabilities(const std::vector<std::vector<double>>& cm,
                                                               const std::deque<std::size_t>& buffer,
                                                               std::size_t n, double w_min);

 private:
  std::vector<std::vector<double>> cm_;
  std::size_t n_;
  double w_min_;
  std::deque<std::size_t> buffer_;
  std::size_t decision_;
};

}  // namespace hrc::vision
