#pragma once
/// @file model_config.hpp
/// Reads the core's parameters (`<prefix>.a`, `<prefix>.max_speedup`, ...) from a service
/// configuration. Kept apart from the DDS node so it can be tested without DDS.

#include <string>

#include "core/collaboration_model.hpp"
#include "hrc/config/reader.hpp"

namespace hrc::collaboration {

/// Reads every model key under `prefix` (e.g. "collaboration.model") into `m`; absent keys keep
/// their value. Errors (value out of range, bad choice, cross-field) are recorded in `cfg` and
/// name the field and the allowed range.
void read_model_config(config::Reader& cfg, const std::string& prefix, ModelConfig& m);

}  // namespace hrc::collaboration
