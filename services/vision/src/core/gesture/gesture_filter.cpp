#include "gesture/gesture_filter.hpp"

#include <algorithm>
#include <stdexcept>

namespace hrc::vision {

std::vector<std::vector<double>> column_normalise(const std::vector<std::vector<std::size_t>>& counts) {
  const std::size_t k = counts.size();
  std::vector<std::vector<double>> cm(k, std::vector<double>(k, 0.0));
  for (std::size_t j = 0; j < k; ++j) {
    double col = 0;
    for (std::size_t i = 0; i < k; ++i) col += static_cast<double>(counts[i][j]);
    for (std::size_t i = 0; i < k; ++i) cm[i][j] = col > 0 ? static_cast<double>(counts[i][j]) / col : (i == j ? 1.0 : 0.0);
  }
  return cm;
}

GestureFilter::GestureFilter(std::vector<std::vector<double>> cm, std::size_t n, double w_min)
    : cm_(std::move(cm)), n_(n), w_min_(w_min), decision_(cm_.empty() ? 0 : cm_.size() - 1) {
  if (n_ == 0 || cm_.empty()) throw std::invalid_argument("GestureFilter needs N > 0 and a confusion matrix");
}

std::vector<double> GestureFilter::class_probabilities(const std::vector<std::vector<double>>& cm,
                                                       const std::deque<std::size_t>& buffer, std::size_t n,
                                                       double w_min) {
  const double dw = (1.0 - w_min) / static_cast<double>(n);
  std::vector<double> probs;
  for (std::size_t i = 0; i < cm.size(); ++i) {
    double prob = 0;
    double w = w_min;
    for (std::size_t cls : buffer) {
      prob += cm[i][cls] * w / static_cast<double>(n);
      w += dw;
    }
    probs.push_back(prob);
  }
  return probs;
}

std::vector<double> GestureFilter::push(std::size_t cls) {
  buffer_.push_back(cls);
  if (buffer_.size() > n_) buffer_.pop_front();
  auto probs = class_probabilities(cm_, buffer_, n_, w_min_);
  decision_ = static_cast<std::size_t>(std::max_element(probs.begin(), probs.end()) - probs.begin());
  return probs;
}

void GestureFilter::reset() {
  buffer_.clear();
  decision_ = cm_.size() - 1;
}

}  // namespace hrc::vision
