#include "input_norm.hpp"

#include <cmath>
#include <stdexcept>

namespace hrc::vision {

InputNormMode parse_input_norm_mode(const std::string& text, const std::string& what) {
  if (text == "off") return InputNormMode::off;
  if (text == "centre") return InputNormMode::centre;
  if (text == "standard") return InputNormMode::standard;
  throw std::invalid_argument(what + " '" + text + "': expected off, centre or standard");
}

std::string to_string(InputNormMode mode) {
  switch (mode) {
    case InputNormMode::centre: return "centre";
    case InputNormMode::standard: return "standard";
    case InputNormMode::off: break;
  }
  return "off";
}

FeatureStats feature_stats(const std::vector<std::vector<float>>& rows) {
  if (rows.empty() || rows.front().empty()) throw std::invalid_argument("feature_stats: no rows or no features");
  const std::size_t d = rows.front().size();
  FeatureStats s{std::vector<double>(d, 0.0), std::vector<double>(d, 0.0)};
  for (const auto& r : rows) {
    if (r.size() != d) throw std::invalid_argument("feature_stats: rows of " + std::to_string(r.size()) + " and " + std::to_string(d) + " features");
    for (std::size_t i = 0; i < d; ++i) s.mean[i] += r[i];
  }
  const auto n = static_cast<double>(rows.size());
  for (auto& m : s.mean) m /= n;
  for (const auto& r : rows)
    for (std::size_t i = 0; i < d; ++i) s.var[i] += (r[i] - s.mean[i]) * (r[i] - s.mean[i]);
  for (auto& v : s.var) v /= n;
  return s;
}

InputNorm::InputNorm(InputNormMode mode, FeatureStats prior, double prior_weight, double eps)
    : mode_(mode), eps_(eps), weight_(prior_weight), mean_(std::move(prior.mean)) {
  if (mean_.empty() || prior.var.size() != mean_.size()) {
    throw std::invalid_argument("InputNorm: prior mean and var need the same number (> 0) of features, found " +
                                std::to_string(mean_.size()) + " and " + std::to_string(prior.var.size()));
  }
  if (!(prior_weight >= 0.0) || !std::isfinite(prior_weight)) {
    throw std::invalid_argument("InputNorm: prior weight " + std::to_string(prior_weight) + ": expected a finite number of frames >= 0");
  }
  if (!(eps > 0.0) || !std::isfinite(eps)) throw std::invalid_argument("InputNorm: eps " + std::to_string(eps) + ": expected a finite number > 0");
  m2_.resize(mean_.size());
  for (std::size_t i = 0; i < mean_.size(); ++i) {
    if (!(prior.var[i] >= 0.0) || !std::isfinite(prior.var[i]) || !std::isfinite(mean_[i])) {
      throw std::invalid_argument("InputNorm: prior feature " + std::to_string(i) + ": expected a finite mean and a finite var >= 0");
    }
    m2_[i] = prior.var[i] * prior_weight;
  }
}

void InputNorm::check_size(const std::vector<float>& x, const char* what) const {
  if (x.size() != mean_.size()) {
    throw std::invalid_argument(std::string("InputNorm::") + what + ": expected " + std::to_string(mean_.size()) +
                                " features, found " + std::to_string(x.size()));
  }
}

void InputNorm::update(const std::vector<float>& x) {
  check_size(x, "update");
  weight_ += 1.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double delta = x[i] - mean_[i];
    mean_[i] += delta / weight_;
    m2_[i] += delta * (x[i] - mean_[i]);
  }
}

std::vector<double> InputNorm::var() const {
  std::vector<double> v(m2_.size(), 0.0);
  if (weight_ > 0.0)
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = m2_[i] / weight_;
  return v;
}

std::vector<float> InputNorm::apply(const std::vector<float>& x) const {
  check_size(x, "apply");
  if (mode_ == InputNormMode::off) return x;
  std::vector<float> out(x.size());
  const bool scale = mode_ == InputNormMode::standard;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double c = x[i] - mean_[i];
    const double v = weight_ > 0.0 ? m2_[i] / weight_ : 0.0;
    out[i] = static_cast<float>(scale ? c / std::sqrt(v + eps_) : c);
  }
  return out;
}

}  // namespace hrc::vision
