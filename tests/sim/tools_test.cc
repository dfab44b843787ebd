// Tool plans and meshes: staggered in time, in view between entering and leaving, out of view
// before and after, with geometry in front of the camera.
#include "sim/tools.h"

#include <gtest/gtest.h>

namespace sdslam {
namespace {

TEST(Tools, PlansAreStaggeredAndTheToolsCrossTheView) {
  Rng rng(3);
  const std::vector<ToolPlan> plans = PlanTools(2, 150, 0.0025, &rng);
  ASSERT_EQ(plans.size(), 2u);
  for (const ToolPlan& p : plans) {
    EXPECT_GE(p.enter_frame, 0);
    EXPECT_GT(p.leave_frame, p.enter_frame);
    EXPECT_LE(p.leave_frame, 150);
    EXPECT_GE(p.side, 0);
    EXPECT_LE(p.side, 3);
  }
  EXPECT_NE(plans[0].enter_frame, plans[1].enter_frame) << "staggered";
  const Camera cam = MakeDefaultCamera(320, 240, 30);
  const ToolPlan& p = plans[0];
  ToolMesh shaft, jaws;
  const int mid = (p.enter_frame + p.leave_frame) / 2;
  ASSERT_TRUE(BuildToolMesh(p, mid, cam, 0.07, &shaft, &jaws)) << "in view half way";
  ASSERT_FALSE(shaft.positions.empty());
  ASSERT_EQ(shaft.positions.size(), shaft.normals.size());
  EXPECT_EQ(shaft.indices.size() % 3, 0u);
  for (uint32_t i : shaft.indices) EXPECT_LT(i, shaft.positions.size() / 3);
  // The jaws (the tip, in the view) are in front of the camera; the shaft may reach behind it.
  ASSERT_FALSE(jaws.positions.empty());
  double min_z = 1e9;
  for (size_t k = 2; k < jaws.positions.size(); k += 3)
    min_z = std::min<double>(min_z, jaws.positions[k]);
  EXPECT_GT(min_z, 0) << "the jaws are in front of the camera";
  if (p.enter_frame > 0) {
    EXPECT_FALSE(BuildToolMesh(p, p.enter_frame - 1, cam, 0.07, &shaft, &jaws));
  }
  EXPECT_FALSE(BuildToolMesh(p, p.leave_frame + 1, cam, 0.07, &shaft, &jaws));
  YamlWriter y;
  DescribeTools(plans, ToolStyle(), &y);
  EXPECT_NE(y.str().find("enter_frame"), std::string::npos) << y.str();
}

}  // namespace
}  // namespace sdslam
