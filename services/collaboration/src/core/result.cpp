#include "core/result.hpp"

namespace hrc::collaboration {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return "invalid_argument";
    case ErrorCode::OutOfRange: return "out_of_range";
    case ErrorCode::Overlap: return "overlap";
    case ErrorCode::EmptyClip: return "empty_clip";
    case ErrorCode::NotAllowed: return "not_allowed";
    case ErrorCode::NotFound: return "not_found";
    case ErrorCode::Parse: return "parse";
    case ErrorCode::Io: return "io";
    case ErrorCode::Conflict: return "conflict";
  }
  return "unknown";
}

}  // namespace hrc::collaboration
