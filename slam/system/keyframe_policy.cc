#include "slam/system/keyframe_policy.h"

#include "core/check.h"
#include "core/enum_names.h"

namespace sdslam {

const char* KeyframePolicyName(KeyframePolicy p) {
  return p == KeyframePolicy::kFixed ? "fixed" : "adaptive";
}

bool ParseKeyframePolicy(const std::string& s, KeyframePolicy* p) {
  return ParseByName(s, {KeyframePolicy::kFixed, KeyframePolicy::kAdaptive}, KeyframePolicyName, p);
}

bool KeyframeOptions::Check(std::string* why) const {
  return CheckOption(every >= 1, "every must be >= 1", why) &&
         CheckOption(template_every >= every, "template_every must be >= every", why) &&
         CheckOption(min_tracked > 0 && min_tracked < 1, "min_tracked must be in (0, 1)", why) &&
         CheckOption(max_gap >= 2, "max_gap must be >= 2", why) &&
         CheckOption(outside > 0 && outside < 1, "outside must be in (0, 1)", why) &&
         CheckOption(out_of_view < 0 || (out_of_view > 0 && out_of_view < 1),
                     "out_of_view must be in (0, 1), or negative for `outside`", why) &&
         CheckOption(max_templates >= 0, "max_templates must be >= 0", why);
}

KeyframeDecision DecideKeyframe(const KeyframeOptions& o, const KeyframeCounts& c) {
  KeyframeDecision d;
  const int gap = c.frame - c.last_keyframe_frame;
  if (o.policy == KeyframePolicy::kFixed) {
    d.keyframe = gap >= o.every;
    d.new_template = d.keyframe && c.frame - c.last_template_frame >= o.template_every;
  } else {
    const int outside = c.tracked - c.tracked_embedded;
    const double view = o.out_of_view < 0 ? o.outside : o.out_of_view;
    d.keyframe = gap >= 2 && (gap >= o.max_gap ||
                              c.tracked_embedded < o.min_tracked * c.tracked_at_last_keyframe);
    const bool leaving = c.nodes_in_view < view * c.nodes;
    d.new_template = d.keyframe && c.frame - c.last_template_frame >= 2 * o.every &&
                     (outside > o.outside * c.tracked || leaving);
    d.template_needed = d.new_template && leaving;
  }
  if (o.policy == KeyframePolicy::kFixed) d.template_needed = d.new_template;
  if (o.max_templates > 0 && c.templates_made >= o.max_templates)
    d.new_template = d.template_needed = false;
  return d;
}

}  // namespace sdslam
