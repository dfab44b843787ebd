#include "sim/scene.h"

#include <gtest/gtest.h>

namespace sdslam {
namespace {

SceneParams Params(int level, double stretch = 0) {
  SceneParams p;
  p.level = level;
  p.seed = 7;
  p.frames = 150;
  p.grid = 41;
  p.stretch = stretch;
  p.texture = cv::Mat(4, 4, CV_8UC3, cv::Scalar(128, 128, 128));  // skip procedural textures here
  return p;
}

struct Motion {
  double max_displacement = 0, max_speed = 0, max_strain = 0, max_height = 0;
};

Motion Measure(const Scene& s, double seconds, double dt) {
  Motion m;
  const TriangleMesh& rest = s.rest();
  MatrixX3d V, prev;
  for (double t = 0; t <= seconds; t += dt) {
    s.Deform(t, &V);
    m.max_displacement = std::max(m.max_displacement, (V - rest.V).rowwise().norm().maxCoeff());
    m.max_height = std::max(m.max_height, V.col(2).cwiseAbs().maxCoeff());
    if (t > 0) m.max_speed = std::max(m.max_speed, (V - prev).rowwise().norm().maxCoeff() / dt);
    for (int f = 0; f < rest.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = rest.F(f, k), b = rest.F(f, (k + 1) % 3);
        const double l0 = (rest.V.row(a) - rest.V.row(b)).norm(), l = (V.row(a) - V.row(b)).norm();
        m.max_strain = std::max(m.max_strain, std::abs(l / l0 - 1));
      }
    prev = V;
  }
  return m;
}

TEST(Scenes, LevelZeroIsExactlyRigid) {
  for (const auto& info : ListScenes()) {
    auto s = MakeScene(info.name, Params(0));
    ASSERT_NE(s, nullptr);
    MatrixX3d V;
    for (double t : {0.0, 0.7, 3.3, 9.9}) {
      s->Deform(t, &V);
      EXPECT_EQ((V - s->rest().V).cwiseAbs().maxCoeff(), 0.0) << info.name << " t=" << t;
    }
  }
}

TEST(Scenes, StartAtRest) {
  for (const auto& info : ListScenes())
    for (int level = 1; level <= 4; ++level) {
      auto s = MakeScene(info.name, Params(level));
      MatrixX3d V;
      s->Deform(0, &V);
      EXPECT_LT((V - s->rest().V).cwiseAbs().maxCoeff(), 1e-12) << info.name << " level " << level;
    }
}

TEST(Scenes, MandalaMotionAndSpeedGrowWithTheLevel) {
  Motion prev;
  for (int level = 0; level <= 4; ++level) {
    const Motion m = Measure(*MakeScene("mandala", Params(level)), 5.0, 1.0 / 30);
    if (level > 0) {
      EXPECT_GT(m.max_displacement, prev.max_displacement * 1.2) << "level " << level;
      EXPECT_GT(m.max_speed, prev.max_speed * 1.2) << "level " << level;
    }
    if (level == 4) {
      EXPECT_NEAR(m.max_height, 0.05, 0.01);  // about 5 cm at level 4
    }
    prev = m;
  }
}

TEST(Scenes, MandalaWaveIsIsometricUnlessStretchIsAsked) {
  // On the default 1 cm mesh the only strain left is chords shortening over the curved wave.
  SceneParams fine = Params(4);
  fine.grid = 101;
  const Motion iso = Measure(*MakeScene("mandala", fine), 3.0, 0.1);
  EXPECT_LT(iso.max_strain, 3e-3);
  const Motion elastic = Measure(*MakeScene("mandala", Params(4, 1.0)), 3.0, 0.1);
  EXPECT_GT(elastic.max_strain, 1e-2);
}

TEST(Scenes, TissueMotionGrowsWithTheLevelAndTheHeartStretches) {
  for (const char* name : {"organ", "heart", "exploration"}) {
    const Motion m2 = Measure(*MakeScene(name, Params(2)), 4.0, 1.0 / 30);
    const Motion m4 = Measure(*MakeScene(name, Params(4)), 4.0, 1.0 / 30);
    EXPECT_GT(m2.max_displacement, 1e-4) << name;
    EXPECT_GT(m4.max_displacement, 1.5 * m2.max_displacement) << name;
    EXPECT_GT(m4.max_speed, 1.5 * m2.max_speed) << name;
  }
  const Motion heart = Measure(*MakeScene("heart", Params(4)), 1.0, 1.0 / 30);
  const Motion organ = Measure(*MakeScene("organ", Params(4)), 4.0, 1.0 / 30);
  EXPECT_GT(heart.max_strain, 0.05);  // beating is not isometric: the dome stretches by > 5 %
  EXPECT_GT(heart.max_strain, 1.5 * organ.max_strain);
}

TEST(Scenes, CamerasLookAtTheSurfaceFromTheStatedDistances) {
  auto organ = MakeScene("organ", Params(2));
  double dmin = 1, dmax = 0;
  for (double t = 0; t < 10; t += 0.05) {
    const double d = organ->SurfaceDistance(t);
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
  }
  EXPECT_GT(dmin, 0.035);
  EXPECT_LT(dmin, 0.055);
  EXPECT_GT(dmax, 0.085);
  EXPECT_LT(dmax, 0.105);
  auto mandala = MakeScene("mandala", Params(2));
  for (double t = 0; t < 12; t += 0.25) {
    const double d = mandala->SurfaceDistance(t);
    EXPECT_GE(d, 0.6);
    EXPECT_LE(d, 0.9);
  }
}

}  // namespace
}  // namespace sdslam
