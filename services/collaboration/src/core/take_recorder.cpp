#include "core/take_recorder.hpp"

#include <cmath>

#include "core/take_io.hpp"

namespace hrc::collaboration {

TakeRecorder::TakeRecorder(std::ostream& out) : out_(out) { out_ << kTakeCsvHeader << '\n'; }

bool TakeRecorder::add(double stamp_s, const Vec9& v, std::uint64_t seq) {
  if (!std::isfinite(stamp_s) || (last_stamp_ && stamp_s <= *last_stamp_)) {
    ++counts_.out_of_order;
    return false;
  }
  if (!out_) return false;
  if (!first_stamp_) first_stamp_ = stamp_s;
  if (last_seq_ && seq > *last_seq_ + 1) counts_.lost += seq - *last_seq_ - 1;
  last_seq_ = seq;
  last_stamp_ = stamp_s;
  const MotionFrame f{stamp_s - *first_stamp_, v};
  out_ << format_take_row(f);
  ++counts_.frames;
  if (!v.allFinite()) ++counts_.untracked;
  counts_.duration_s = f.t;
  return true;
}

}  // namespace hrc::collaboration
