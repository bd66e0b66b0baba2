#pragma once
/// @file metrics.hpp
/// Classification metrics: confusion matrix, accuracy, per-class precision/recall/F1 and the mean
/// network output confidence of true positives, false positives and false negatives.
///
/// @par External documentation
/// The TP/FP/FN confidence groups follow Table 1 of: Baptista et al., "Human-robot collaborative
/// manufacturing cell with learning-based interaction abilities", Robotics 13(7), 2024,
/// doi:10.3390/robotics13070107.

#include <cstddef>
#include <string>
#include <vector>

namespace hrc::ml {

/// Running mean and (population) standard deviation.
struct RunningStats {
  std::size_t count{0};
  double sum{0.0};
  double sum_sq{0.0};
  void add(double v) { ++count; sum += v; sum_sq += v * v; }
  [[nodiscard]] double mean() const;
  [[nodiscard]] double stddev() const;
};

/// Metrics of one class (one-vs-rest).
struct ClassMetrics {
  std::string name;
  std::size_t support{0};  ///< number of samples whose truth is this class
  std::size_t tp{0}, fp{0}, fn{0};
  double precision{0.0}, recall{0.0}, f1{0.0};
  RunningStats conf_tp;  ///< confidence of the predicted class on true positives
  RunningStats conf_fp;  ///< confidence of the (wrong) predicted class on false positives
  RunningStats conf_fn;  ///< confidence the model gave to the true class on false negatives
};

/// Summary of a classification run.
struct ClassificationReport {
  std::vector<std::string> classes;
  std::vector<std::vector<std::size_t>> confusion;  ///< [truth][prediction]
  std::vector<ClassMetrics> per_class;
  std::size_t total{0};
  double accuracy{0.0};
  double macro_precision{0.0}, macro_recall{0.0}, macro_f1{0.0};
  /// Mean of the per-class recalls over classes with support (the paper's "mean true-positive rate").
  double mean_tp_rate{0.0};
};

/// Confusion matrix that also accumulates output confidences.
/// Rows are ground truth, columns predictions. A prediction class may have no truth samples
/// (for example a "none / unsure" rejection column).
class ConfusionMatrix {
 public:
  explicit ConfusionMatrix(std::vector<std::string> classes);

  /// Adds one sample. @param conf_pred output confidence of the predicted class;
  /// @param conf_truth output confidence of the true class (used for false negatives).
  void add(std::size_t truth, std::size_t pred, double conf_pred = 0.0, double conf_truth = 0.0);

  /// Adds one sample from a probability vector (size = number of classes).
  void add_probs(std::size_t truth, const std::vector<float>& probs);

  [[nodiscard]] std::size_t count(std::size_t truth, std::size_t pred) const;
  [[nodiscard]] std::size_t size() const { return classes_.size(); }
  [[nodiscard]] const std::vector<std::string>& classes() const { return classes_; }

  /// Computes accuracy, per-class and macro metrics.
  [[nodiscard]] ClassificationReport report() const;

 private:
  std::vector<std::string> classes_;
  std::vector<std::vector<std::size_t>> counts_;
  std::vector<RunningStats> conf_tp_, conf_fp_, conf_fn_;
};

/// Index of the largest element (first one on ties); 0 for an empty vector.
[[nodiscard]] std::size_t argmax(const std::vector<float>& v);

}  // namespace hrc::ml
