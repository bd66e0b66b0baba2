#pragma once
/// @file trigger_gate_text.hpp
/// How hrc collab cmd and hrc collab watch say why a TriggerScore below its level did not fire.
#include "hrc_idl/collaboration.hpp"

namespace hrc::collaboration::client {

struct GateText {
  const char* phrase;  ///< appended to a score for people: ", but ..." ("" when no gate rejected it)
  const char* name;    ///< for JSON: none, end, too_short, too_long, off_plane, spatial
};

inline GateText gate_text(hrc_collaboration::msg::TriggerGate g) {
  using G = hrc_collaboration::msg::TriggerGate;
  switch (g) {
    case G::TRIGGER_GATE_END: return {", but the end of the gesture does not match", "end"};
    case G::TRIGGER_GATE_TOO_SHORT: return {", but too short for the gesture", "too_short"};
    case G::TRIGGER_GATE_TOO_LONG: return {", but too long for the gesture", "too_long"};
    case G::TRIGGER_GATE_OFF_PLANE: return {", but it moves across the gesture's plane", "off_plane"};
    case G::TRIGGER_GATE_SPATIAL: return {", but in 3-D it is unlike the gesture's performances", "spatial"};
    default: return {"", "none"};
  }
}

}  // namespace hrc::collaboration::client
