// The job a keyframe hands the mapping stage: its points, the map's estimate of those the
// template holds, and the covisible keyframes chosen most recent first and far enough apart.
#include "slam/system/mapping_job.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/mesh.h"

namespace sdslam {
namespace {

TEST(MappingJob, CovisibleKeyframesAndTheMapsEstimate) {
  DeformableMap map;
  map.SetTemplate(MakeGridMesh(
      3, 3, [](double u, double v) { return Eigen::Vector3d(-0.5 + u, -0.5 + v, 2.0); }));
  const Camera cam = MakeDefaultCamera(640, 480, 30);
  // Points 0..3; 0 and 1 in the template, 1 without a patch (not in the embedding).
  for (int i = 0; i < 4; ++i) {
    MapPoint p;
    p.embedded = i < 2;
    p.emb.face = 0;
    p.emb.bary = Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
    if (i != 1) p.patch.levels.resize(1);
    map.AddPoint(p);
  }
  map.RebuildEmbedding();
  // Keyframes at frames 0, 5, 20 and 30; the last sees all four points, the others some.
  const int frames[4] = {0, 5, 20, 30};
  for (int k = 0; k < 4; ++k) {
    KeyFrame kf;
    kf.frame = frames[k];
    for (int i = 0; i < 4; ++i)
      if (k == 3 || i != k) {
        kf.ids.push_back(PointId{i});
        kf.uv.emplace_back(320 + 10 * i + k, 240);
      }
    map.keyframes().push_back(kf);
  }
  MappingJobContext c;
  c.camera = cam;
  c.covisible_min_gap = 10;
  c.generation = 2;
  const MappingJob job = MakeMappingJob(map, 3, false, c);
  EXPECT_EQ(job.frame, 30);
  EXPECT_EQ(job.generation, 2);
  EXPECT_TRUE(job.plane_start) << "a map after a loss starts from a plane";
  ASSERT_EQ(job.ids.size(), 4u);
  EXPECT_EQ(job.has_map, (std::vector<bool>{true, false, false, false}));
  EXPECT_NEAR(job.map_in_cam[0].z(), 2.0, 1e-12) << "the face's centroid at depth 2";
  EXPECT_NEAR(job.x[2].x(), (343 - cam.cx) / cam.fx, 1e-12);
  EXPECT_EQ(job.map_nodes_in_cam.rows(), 9);
  // Frame 20 (10 frames back) and frame 5 (15 more); frame 0 is only 5 frames from 5.
  ASSERT_EQ(job.others.size(), 2u);
  EXPECT_TRUE(std::isnan(job.others[0][2].x())) << "keyframe at 20 did not see point 2";
  EXPECT_FALSE(std::isnan(job.others[0][1].x()));
  EXPECT_TRUE(std::isnan(job.others[1][1].x())) << "keyframe at 5 did not see point 1";
  EXPECT_NEAR(job.others[1][0].x(), (321 - cam.cx) / cam.fx, 1e-12);
  // The first template: no map estimate; the later keyframes are the covisible ones.
  const MappingJob first = MakeMappingJob(map, 0, true, c);
  EXPECT_EQ(first.has_map, (std::vector<bool>{false, false, false}));
  EXPECT_EQ(first.others.size(), 3u);
  EXPECT_EQ(first.map_nodes_in_cam.rows(), 0);
}

// The window adjustment's part: the last keyframes of the active template, and with
// `window_first_keyframes` only while the template has no more keyframes than that.
TEST(MappingJob, TheWindowOnlyAtATemplatesFirstKeyframesWhenAsked) {
  DeformableMap map;
  map.SetTemplate(MakeGridMesh(
      3, 3, [](double u, double v) { return Eigen::Vector3d(-0.5 + u, -0.5 + v, 2.0); }));
  for (int i = 0; i < 3; ++i) {
    MapPoint p;
    p.embedded = true;
    p.emb.face = i;
    p.emb.bary = Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
    p.patch.levels.resize(1);
    map.AddPoint(p);
  }
  map.RebuildEmbedding();
  for (int k = 0; k < 6; ++k) {
    KeyFrame kf;
    kf.frame = 10 * k;
    kf.template_index = map.active_template();
    kf.nodes = map.nodes();
    for (int i = 0; i < 3; ++i) {
      kf.ids.push_back(PointId{i});
      kf.uv.emplace_back(300 + 10 * i, 240);
    }
    map.keyframes().push_back(kf);
  }
  MappingJobContext c;
  c.camera = MakeDefaultCamera(640, 480, 30);
  c.window_keyframes = 3;
  for (int first : {0, 4}) {
    c.window_first_keyframes = first;
    for (int k = 1; k < 6; ++k) {
      const MappingJob job = MakeMappingJob(map, k, false, c);
      const bool expected = first == 0 || k + 1 <= first;  // keyframe k is the (k+1)-th
      EXPECT_EQ(!job.window_views.empty(), expected) << "first " << first << ", keyframe " << k;
      if (expected) {
        EXPECT_EQ(job.window_keyframes.back(), k);
        EXPECT_EQ(job.window_keyframes.size(), static_cast<size_t>(std::min(k + 1, 3)));
      }
    }
  }
}

}  // namespace
}  // namespace sdslam
