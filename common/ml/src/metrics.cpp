#include "hrc/ml/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hrc::ml {

double RunningStats::mean() const { return count == 0 ? 0.0 : sum / static_cast<double>(count); }

double RunningStats::stddev() const {
  if (count == 0) return 0.0;
  const double m = mean();
  return std::sqrt(std::max(0.0, sum_sq / static_cast<double>(count) - m * m));
}

ConfusionMatrix::ConfusionMatrix(std::vector<std::string> classes)
    : classes_(std::move(classes)),
      counts_(classes_.size(), std::vector<std::size_t>(classes_.size(), 0)),
      conf_tp_(classes_.size()), conf_fp_(classes_.size()), conf_fn_(classes_.size()) {}

void ConfusionMatrix::add(std::size_t truth, std::size_t pred, double conf_pred, double conf_truth) {
  if (truth >= size() || pred >= size()) {
    throw std::out_of_range("ConfusionMatrix::add: class index out of range");
  }
  ++counts_[truth][pred];
  if (truth == pred) {
    conf_tp_[truth].add(conf_pred);
  } else {
    conf_fp_[pred].add(conf_pred);
    conf_fn_[truth].add(conf_truth);
  }
}

void ConfusionMatrix::add_probs(std::size_t truth, const std::vector<float>& probs) {
  const std::size_t pred = argmax(probs);
  add(truth, pred, probs.at(pred), probs.at(truth));
}

std::size_t ConfusionMatrix::count(std::size_t truth, std::size_t pred) const {
  return counts_.at(truth).at(pred);
}

namespace {
double ratio(std::size_t num, std::size_t den) {
  return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
}
}  // namespace

ClassificationReport ConfusionMatrix::report() const {
  ClassificationReport r;
  r.classes = classes_;
  r.confusion = counts_;
  const std::size_t n = size();
  std::size_t correct = 0;
  std::size_t with_support = 0;
  for (std::size_t c = 0; c < n; ++c) {
    ClassMetrics m;
    m.name = classes_[c];
    m.tp = counts_[c][c];
    for (std::size_t o = 0; o < n; ++o) {
      m.support += counts_[c][o];
      if (o != c) { m.fn += counts_[c][o]; m.fp += counts_[o][c]; }
    }
    m.precision = ratio(m.tp, m.tp + m.fp);
    m.recall = ratio(m.tp, m.support);
    m.f1 = (m.precision + m.recall) > 0 ? 2 * m.precision * m.recall / (m.precision + m.recall) : 0.0;
    m.conf_tp = conf_tp_[c];
    m.conf_fp = conf_fp_[c];
    m.conf_fn = conf_fn_[c];
    r.total += m.support;
    correct += m.tp;
    if (m.support > 0) {
      ++with_support;
      r.macro_precision += m.precision;
      r.macro_recall += m.recall;
      r.macro_f1 += m.f1;
    }
    r.per_class.push_back(std::move(m));
  }
  r.accuracy = ratio(correct, r.total);
  if (with_support > 0) {
    const auto k = static_cast<double>(with_support);
    r.macro_precision /= k;
    r.macro_recall /= k;
    r.macro_f1 /= k;
  }
  r.mean_tp_rate = r.macro_recall;
  return r;
}

std::size_t argmax(const std::vector<float>& v) {
  if (v.empty()) return 0;
  return static_cast<std::size_t>(std::distance(v.begin(), std::max_element(v.begin(), v.end())));
}

}  // namespace hrc::ml
