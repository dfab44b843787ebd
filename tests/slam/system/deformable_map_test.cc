// The map's bookkeeping: the embedding's slots, template swaps and their archive, the support
// of new points, on a 3 x 3-node grid whose answers are known by hand.
#include "slam/system/deformable_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace sdslam {
namespace {

// Nodes (x, y) for x, y in {0, 1, 2} at z = 1: node 3y + x; two triangles per cell.
TriangleMesh Grid3(double z = 1) {
  TriangleMesh m;
  m.V.resize(9, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) m.V.row(3 * y + x) << x, y, z;
  m.F.resize(8, 3);
  int f = 0;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      const int a = 3 * y + x;
      m.F.row(f++) << a, a + 1, a + 4;
      m.F.row(f++) << a, a + 4, a + 3;
    }
  return m;
}

MapPoint Point(bool embedded, bool alive, int face) {
  MapPoint p;
  p.embedded = embedded;
  p.emb.face = face;
  p.emb.bary = Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
  if (alive) p.patch.levels.resize(1);
  return p;
}

TEST(DeformableMap, EmbeddingHoldsTheLiveEmbeddedPointsInIdOrder) {
  DeformableMap map;
  map.SetTemplate(Grid3());
  EXPECT_EQ(Index(map.AddPoint(Point(true, true, 0)).id), 0);
  map.AddPoint(Point(false, true, 1));
  map.AddPoint(Point(true, false, 2));  // no patch: not usable
  map.AddPoint(Point(true, true, 5));
  map.RebuildEmbedding();
  const Embedding& e = map.embedding();
  ASSERT_EQ(e.size(), 2);
  EXPECT_EQ(e.slot(PointId{0}), 0);
  EXPECT_EQ(e.slot(PointId{1}), -1);
  EXPECT_EQ(e.slot(PointId{2}), -1);
  EXPECT_EQ(e.slot(PointId{3}), 1);
  EXPECT_EQ(e.slot(PointId{99}), -1) << "an id the map has not seen";
  EXPECT_EQ(Index(e.id(1)), 3);
  EXPECT_EQ(e[1].face, 5);
  // Face 5 = cell (0, 1)'s second triangle: nodes 3, 7, 6; its centroid.
  EXPECT_TRUE(map.PointInWorld(1).isApprox(Eigen::Vector3d(1.0 / 3, 5.0 / 3, 1), 1e-12));
  Rigid3d cam_from_world;
  cam_from_world.translation = Eigen::Vector3d(0, 0, 2);
  EXPECT_DOUBLE_EQ(map.NodesInCamera(cam_from_world)(4, 2), 3);
}

TEST(DeformableMap, ANewTemplateArchivesTheOldOneAndUnembedsEveryPoint) {
  DeformableMap map;
  EXPECT_TRUE(map.Meshes().empty());
  map.SetTemplate(Grid3(1));
  MatrixX3d moved = map.nodes();
  moved(4, 2) = 1.5;
  map.set_nodes(moved);
  map.AddPoint(Point(true, true, 0));
  map.SetTemplate(Grid3(2));
  EXPECT_FALSE(map.points()[0].embedded);
  EXPECT_DOUBLE_EQ(map.nodes()(4, 2), 2) << "the new template starts at rest";
  const auto meshes = map.Meshes();
  ASSERT_EQ(meshes.size(), 4u);
  EXPECT_EQ(meshes[0].first, "template_000_rest");
  EXPECT_EQ(meshes[1].first, "template_000_last");
  EXPECT_EQ(meshes[2].first, "template_001_rest");
  EXPECT_DOUBLE_EQ(meshes[0].second.V(4, 2), 1);
  EXPECT_DOUBLE_EQ(meshes[1].second.V(4, 2), 1.5) << "the last estimate of the archived one";
  map.Close();
  EXPECT_FALSE(map.has_template());
  EXPECT_TRUE(map.points().empty());
  EXPECT_EQ(map.embedding().size(), 0);
  EXPECT_EQ(map.Meshes().size(), 4u) << "closing archives the active template once";
}

// Relocalisation's template store: an inactive template keeps its members (embedding and
// reference geometry) and its last estimate, and activating it again restores them; a patch
// taken since gets the template's rest shape seen from its frame.
TEST(DeformableMap, AnInactiveTemplateKeepsItsMembersAndComesBackAsItWas) {
  DeformableMap map;
  map.SetTemplate(Grid3(1));
  MapPoint a = Point(true, true, 0), b = Point(true, true, 3);
  a.tri_ref[0] = Eigen::Vector3d(7, 7, 7);
  map.AddPoint(a);
  map.AddPoint(b);
  MatrixX3d moved = map.nodes();
  moved(4, 2) = 1.5;
  map.set_nodes(moved);
  map.RebuildEmbedding();
  Eigen::Vector3d pa;
  ASSERT_TRUE(map.InTemplate(0, PointId{0}, &pa));
  EXPECT_TRUE(pa.isApprox(map.PointInWorld(0), 1e-12));
  // Template 1: only a new point 2, on face 1.
  map.SetTemplate(Grid3(2));
  map.AddPoint(Point(true, true, 1));
  map.RebuildEmbedding();
  EXPECT_EQ(map.active_template(), 1);
  EXPECT_TRUE(map.points()[0].stored);
  EXPECT_FALSE(map.InTemplate(1, PointId{0}));
  Eigen::Vector3d pa0;
  ASSERT_TRUE(map.InTemplate(0, PointId{0}, &pa0)) << "a member of the inactive template";
  EXPECT_TRUE(pa0.isApprox(pa, 1e-12)) << "at template 0's last estimate";
  EXPECT_FALSE(map.InTemplate(0, PointId{2}));
  // Point 1's patch is taken anew under template 1.
  map.points()[1].anchor += 1;
  map.points()[1].ref_cam_from_world.translation = Eigen::Vector3d(0, 0, 10);
  map.ActivateTemplate(0);
  EXPECT_EQ(map.active_template(), 0);
  EXPECT_DOUBLE_EQ(map.nodes()(4, 2), 1.5) << "its last estimate, not its rest shape";
  EXPECT_TRUE(map.points()[0].embedded);
  EXPECT_TRUE(map.points()[1].embedded);
  EXPECT_FALSE(map.points()[2].embedded);
  EXPECT_EQ(map.embedding().size(), 2);
  EXPECT_EQ(map.points()[0].tri_ref[0], Eigen::Vector3d(7, 7, 7)) << "restored as stored";
  // Face 3 = nodes 1, 5, 4 at rest (z = 1), seen from z = -10: z = 11.
  EXPECT_DOUBLE_EQ(map.points()[1].tri_ref[0].z(), 11) << "rest shape from the new patch's frame";
  // Back to template 1: point 2 again, the others out.
  map.ActivateTemplate(1);
  EXPECT_TRUE(map.points()[2].embedded);
  EXPECT_FALSE(map.points()[0].embedded);
  EXPECT_EQ(map.embedding().size(), 1);
  // The meshes keep their creation order and names.
  const auto meshes = map.Meshes();
  ASSERT_EQ(meshes.size(), 4u);
  EXPECT_EQ(meshes[1].first, "template_000_last");
  EXPECT_DOUBLE_EQ(meshes[1].second.V(4, 2), 1.5);
  EXPECT_DOUBLE_EQ(meshes[3].second.V(4, 2), 2);
}

TEST(DeformableMap, ANewRestShapeKeepsTheEmbeddingAndTheArchiveFollows) {
  DeformableMap map;
  map.SetTemplate(Grid3());
  map.AddPoint(Point(true, true, 3));
  map.RebuildEmbedding();
  // The rest shape stretched by 2 in x: lengths and the record follow, the point stays put in
  // its face.
  MatrixX3d rest = Grid3().V;
  rest.col(0) *= 2;
  map.SetRestShape(rest);
  EXPECT_EQ(map.embedding().size(), 1);
  EXPECT_EQ(map.embedding()[0].face, 3);
  EXPECT_EQ(map.num_templates(), 1);
  EXPECT_DOUBLE_EQ(map.tmpl().V_rest(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(map.template_record(0).tmpl.V_rest(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(map.template_record(0).mesh.V(2, 0), 4.0);
  double longest = 0;
  for (double l : map.tmpl().rest_length) longest = std::max(longest, l);
  EXPECT_NEAR(longest, std::sqrt(5.0), 1e-12) << "a cell's diagonal, 2 x 1";
  EXPECT_EQ(map.nodes().rows(), 9) << "the current nodes are the caller's to set";
}

TEST(DeformableMap, SupportGrowsByRingsFromTheObservedFaces) {
  DeformableMap map;
  map.SetTemplate(Grid3());
  const Template& t = map.tmpl();
  // Face 0 holds nodes 0, 1, 4. Zero rings: those are level 2; one ring more reaches every
  // node sharing a face with them: all but node 6 (its faces 4, 5 hold 3, 4, 7 and 3, 7, 6).
  const std::vector<char> s = SupportedNodes(t, {0, 0}, 0);
  ASSERT_EQ(s.size(), 9u);
  for (int v : {0, 1, 4}) EXPECT_EQ(s[v], 2) << v;
  for (int v : {2, 3, 5, 7, 8}) EXPECT_EQ(s[v], 1) << v;
  EXPECT_EQ(s[6], 0);
  EXPECT_TRUE(FaceSupported(t, s, 0, false));
  EXPECT_FALSE(FaceSupported(t, s, 7, false)) << "face 7 = 4, 8, 7: only node 4 at level 2";
  EXPECT_TRUE(FaceSupported(t, s, 7, true)) << "one ring wider";
  EXPECT_FALSE(FaceSupported(t, {}, 0, true)) << "no support after a loss";
  EXPECT_FALSE(FaceSupported(t, std::vector<char>(4, 2), 0, true)) << "made for another template";
}

}  // namespace
}  // namespace sdslam
