// Both keyframe rules on counts whose right answer is known by hand.
#include "slam/system/keyframe_policy.h"

#include <gtest/gtest.h>

namespace sdslam {
namespace {

KeyframeCounts Steady(int frame) {
  KeyframeCounts c;
  c.frame = frame;
  c.last_keyframe_frame = 0;
  c.last_template_frame = 0;
  c.tracked = 200;
  c.tracked_embedded = 200;
  c.tracked_at_last_keyframe = 200;
  c.nodes = 196;
  c.nodes_in_view = 196;
  c.templates_made = 1;
  return c;
}

TEST(KeyframePolicy, FixedRuleCountsFramesOnly) {
  KeyframeOptions o;
  o.policy = KeyframePolicy::kFixed;
  o.every = 5;
  o.template_every = 25;
  for (int f = 1; f <= 60; ++f) {
    KeyframeCounts c = Steady(f);
    c.last_keyframe_frame = f - (f % 5 == 0 ? 5 : f % 5);
    c.tracked_embedded = 3;  // what the adaptive rule looks at does not matter here
    const KeyframeDecision d = DecideKeyframe(o, c);
    EXPECT_EQ(d.keyframe, f % 5 == 0) << f;
    EXPECT_EQ(d.new_template, f % 5 == 0 && f >= 25) << f;
    EXPECT_EQ(d.template_needed, d.new_template) << f;
  }
}

TEST(KeyframePolicy, AdaptiveKeyframeWhenTrackedPointsFallOrTheGapIsLong) {
  KeyframeOptions o;  // min_tracked 0.75, max_gap 10
  KeyframeCounts c = Steady(4);
  EXPECT_FALSE(DecideKeyframe(o, c).keyframe) << "all points still tracked";
  c.tracked_embedded = 151;  // 0.755 of 200
  EXPECT_FALSE(DecideKeyframe(o, c).keyframe);
  c.tracked_embedded = 149;  // 0.745 of 200
  EXPECT_TRUE(DecideKeyframe(o, c).keyframe);
  c.frame = 1;  // ... but never on the frame after a keyframe
  EXPECT_FALSE(DecideKeyframe(o, c).keyframe);
  KeyframeCounts g = Steady(9);
  EXPECT_FALSE(DecideKeyframe(o, g).keyframe);
  g.frame = 10;
  EXPECT_TRUE(DecideKeyframe(o, g).keyframe) << "max_gap reached";
}

TEST(KeyframePolicy, AdaptiveTemplateWhenPointsAreOutsideOrTheTemplateOutOfView) {
  KeyframeOptions o;  // outside 0.3, every 5: templates at least 10 frames apart
  KeyframeCounts c = Steady(12);
  c.last_keyframe_frame = 2;  // a keyframe by the gap
  EXPECT_TRUE(DecideKeyframe(o, c).keyframe);
  EXPECT_FALSE(DecideKeyframe(o, c).new_template) << "everything is in the template and in view";
  c.tracked_embedded = 139;  // 61 of 200 outside: more than 0.3
  EXPECT_TRUE(DecideKeyframe(o, c).new_template);
  c.tracked_embedded = 141;  // 59 outside
  EXPECT_FALSE(DecideKeyframe(o, c).new_template);
  c.tracked_embedded = 200;
  c.nodes_in_view = 58;  // below 0.3 of 196 = 58.8
  EXPECT_TRUE(DecideKeyframe(o, c).new_template);
  c.last_template_frame = 3;  // only 9 frames since the last template
  EXPECT_FALSE(DecideKeyframe(o, c).new_template);
  c.last_template_frame = 0;
  o.max_templates = 1;  // one made already
  EXPECT_TRUE(DecideKeyframe(o, c).keyframe);
  EXPECT_FALSE(DecideKeyframe(o, c).new_template);
}

TEST(KeyframePolicy, TheViewsPartHasItsOwnThresholdWhenGiven) {
  KeyframeOptions o;
  o.outside = 0.95;     // the points' part: only when nearly every tracked point is outside
  o.out_of_view = 0.5;  // the view's: fewer than half the nodes in view
  KeyframeCounts c = Steady(12);
  c.last_keyframe_frame = 2;
  c.tracked_embedded = 20;  // 180 of 200 outside: under 0.95
  EXPECT_FALSE(DecideKeyframe(o, c).new_template);
  c.tracked_embedded = 9;  // 191 outside: over 0.95
  EXPECT_TRUE(DecideKeyframe(o, c).new_template);
  EXPECT_FALSE(DecideKeyframe(o, c).template_needed) << "the template is still in view";
  c.tracked_embedded = 200;
  c.nodes_in_view = 99;  // over 0.5 of 196 = 98
  EXPECT_FALSE(DecideKeyframe(o, c).new_template);
  EXPECT_FALSE(DecideKeyframe(o, c).template_needed);
  c.nodes_in_view = 97;
  EXPECT_TRUE(DecideKeyframe(o, c).new_template);
  EXPECT_TRUE(DecideKeyframe(o, c).template_needed) << "leaving the view";
  o.max_templates = 1;
  EXPECT_FALSE(DecideKeyframe(o, c).template_needed) << "no template at all past the limit";
  o.max_templates = 0;
  o.out_of_view = -1;     // negative: `outside` for both parts again
  c.nodes_in_view = 186;  // 0.949 of 196
  EXPECT_TRUE(DecideKeyframe(o, c).new_template);
}

TEST(KeyframePolicy, OptionsAreChecked) {
  std::string why;
  KeyframeOptions o;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.template_every = 3;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("template_every must be >= every"), std::string::npos) << why;
  o = KeyframeOptions();
  o.min_tracked = 1;
  EXPECT_FALSE(o.Check(&why));
  o = KeyframeOptions();
  o.max_gap = 1;
  EXPECT_FALSE(o.Check(&why));
  o = KeyframeOptions();
  o.out_of_view = 1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("out_of_view"), std::string::npos) << why;
  o.out_of_view = 0.4;
  EXPECT_TRUE(o.Check(&why)) << why;
  KeyframePolicy p;
  EXPECT_TRUE(ParseKeyframePolicy("fixed", &p));
  EXPECT_EQ(p, KeyframePolicy::kFixed);
  EXPECT_STREQ(KeyframePolicyName(p), "fixed");
  EXPECT_FALSE(ParseKeyframePolicy("sometimes", &p));
}

}  // namespace
}  // namespace sdslam
