#include "core/score_baseline.hpp"

#include <algorithm>
#include <cmath>

namespace hrc::collaboration {

namespace {
const double kLogLo = std::log(ScoreBaseline::kLo);
const double kBinWidth = (std::log(ScoreBaseline::kHi) - std::log(ScoreBaseline::kLo)) / ScoreBaseline::kBins;
}  // namespace

ScoreBaseline::ScoreBaseline(std::size_t capacity) : ring_(std::max<std::size_t>(capacity, 1)) {}

int ScoreBaseline::bin_of(double score) {
  if (!(score > kLo)) return std::isnan(score) ? kBins - 1 : 0;
  if (!(score < kHi)) return kBins - 1;
  return std::clamp(static_cast<int>((std::log(score) - kLogLo) / kBinWidth), 0, kBins - 1);
}

double ScoreBaseline::bin_centre(int bin) { return std::exp(kLogLo + (bin + 0.5) * kBinWidth); }

void ScoreBaseline::push(double score) {
  const auto b = static_cast<std::uint8_t>(bin_of(score));
  if (count_ == ring_.size()) --hist_[ring_[next_]];
  else ++count_;
  ring_[next_] = b;
  ++hist_[b];
  next_ = (next_ + 1) % ring_.size();
}

void ScoreBaseline::clear() {
  hist_.fill(0);
  next_ = count_ = 0;
}

double ScoreBaseline::quantile(double q) const {
  if (count_ == 0) return 0.0;
  const auto k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_))));
  std::size_t cum = 0;
  for (int b = 0; b < kBins; ++b) {
    cum += hist_[static_cast<std::size_t>(b)];
    if (cum >= k) return bin_centre(b);
  }
  return bin_centre(kBins - 1);
}

}  // namespace hrc::collaboration
