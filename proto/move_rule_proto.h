// MoveRule (core/ariso/base/move_rule.h) to and from ariso.v1, for the server
// and ariso-client alike.
//
//   r.set_move_rule(MoveRuleToProto(MoveRule::kStrict));
//   std::optional<MoveRule> rule = MoveRuleFromProto(r.move_rule());   // nullopt: unknown value
#pragma once

#include <optional>

#include "ariso/base/move_rule.h"
#include "isosurface.pb.h"

namespace ariso {

inline v1::MoveRule MoveRuleToProto(MoveRule rule) {
  switch (rule) {
    case MoveRule::kStrict: return v1::MOVE_RULE_STRICT;
    case MoveRule::kPaper: return v1::MOVE_RULE_PAPER;
    case MoveRule::kChecked: break;
  }
  return v1::MOVE_RULE_CHECKED;
}

// nullopt for a value this version does not know.
inline std::optional<MoveRule> MoveRuleFromProto(v1::MoveRule rule) {
  switch (rule) {
    case v1::MOVE_RULE_CHECKED: return MoveRule::kChecked;
    case v1::MOVE_RULE_STRICT: return MoveRule::kStrict;
    case v1::MOVE_RULE_PAPER: return MoveRule::kPaper;
    default: return std::nullopt;
  }
}

}  // namespace ariso
