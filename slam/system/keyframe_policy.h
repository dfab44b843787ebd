// When a tracked frame becomes a keyframe, and when a keyframe also asks the mapping for a new
// template (paper section III, Fig. 2; DefSLAM's rule and this project's adaptive one). A pure
// function of the options and a few counts, so that both rules are tested on their own.
#pragma once

#include <string>

namespace sdslam {

// fixed: the original code's rule (a keyframe every `every` frames, a new template every
// `template_every`); adaptive: a keyframe when the tracked template points fall below a share
// of those at the last keyframe (or after `max_gap` frames), a new template when a large share
// of the tracked points lies outside the template or most of it is out of view.
enum class KeyframePolicy { kFixed, kAdaptive };
const char* KeyframePolicyName(KeyframePolicy p);
bool ParseKeyframePolicy(const std::string& s, KeyframePolicy* p);

struct KeyframeOptions {
  KeyframePolicy policy = KeyframePolicy::kAdaptive;
  int every = 5;              // fixed: a keyframe every N frames, >= 1; adaptive: templates at
                              // least 2N frames apart
  int template_every = 25;    // fixed: a new template every M frames, >= every
  double min_tracked = 0.75;  // adaptive: keyframe when the tracked template points fall below
                              // this share of those at the last keyframe, (0, 1)
  int max_gap = 10;           // adaptive: a keyframe after this many frames at the latest, >= 2
  double outside = 0.3;  // adaptive: new template when more than this share of the tracked points
                         // is outside the template, or fewer than this share of its nodes is in
                         // view, (0, 1)
  // adaptive: the view's part of the rule alone, when in (0, 1): a new template when fewer than
  // this share of its nodes is in view; negative: `outside` (both parts one threshold).
  double out_of_view = -1;
  int max_templates =
      0;  // no new template once this many were made (the first included); 0: no limit
  bool Check(std::string* why) const;
};

// What the policy looks at, counted on the frame just tracked.
struct KeyframeCounts {
  int frame = 0;
  int last_keyframe_frame = 0;
  int last_template_frame = 0;
  int tracked = 0;                   // tracked points
  int tracked_embedded = 0;          // ... of them in the template
  int tracked_at_last_keyframe = 0;  // tracked template points right after the last keyframe
  int nodes = 0;                     // template nodes
  int nodes_in_view = 0;             // ... that project into the image
  int templates_made = 0;
};

struct KeyframeDecision {
  bool keyframe = false;
  bool new_template = false;  // only with a keyframe
  // ... and the current template is leaving the view (adaptive: the view's part of the rule;
  // fixed: every new template).
  bool template_needed = false;
};

KeyframeDecision DecideKeyframe(const KeyframeOptions& options, const KeyframeCounts& counts);

}  // namespace sdslam
