// A new template's rest shape carried over from the one it replaces, on shapes whose answer is
// known: a flat rest sheet bent into a cylinder, and a rigidly moved copy of it.
#include "slam/system/rest_transfer.h"

#include <cmath>

#include <gtest/gtest.h>

#include "slam/deformation/template.h"

namespace sdslam {
namespace {

// The old template: a flat 1 x 1 m sheet at rest (z = 0 in the world), a 41 x 41 grid (fine
// enough that its chords of the bent sheet below stay within 0.2 mm of the arc).
TriangleMesh Sheet() {
  return MakeGridMesh(41, 41,
                      [](double u, double v) { return Eigen::Vector3d(u - 0.5, v - 0.5, 0); });
}

// The sheet bent isometrically about the y axis (radius r): x = r sin(s / r), z = r (1 - cos).
Eigen::Vector3d Bent(const Eigen::Vector3d& rest, double r) {
  return Eigen::Vector3d(r * std::sin(rest.x() / r), rest.y(), r * (1 - std::cos(rest.x() / r)));
}

// The world seen from a camera 1.5 m in front of the sheet (world z = -1.5 is the camera).
Rigid3d CamFromWorld() {
  Rigid3d T;
  T.translation = Eigen::Vector3d(0, 0, 1.5);
  return T;
}

MatrixX3d InCamera(const MatrixX3d& world) {
  MatrixX3d c = world;
  for (Eigen::Index i = 0; i < c.rows(); ++i)
    c.row(i) = (CamFromWorld() * Eigen::Vector3d(world.row(i))).transpose();
  return c;
}

TEST(RestTransfer, CarriedVerticesTakeTheOldRestAndTheOthersFollowTheSnapshot) {
  const TriangleMesh old = Sheet();
  const double r = 0.6;
  MatrixX3d old_now = old.V;  // the old template's estimate: bent
  for (Eigen::Index i = 0; i < old_now.rows(); ++i)
    old_now.row(i) = Bent(old.V.row(i).transpose(), r).transpose();
  // The new template: a finer grid over the bent surface's material square [-0.3, 0.8] x
  // [-0.3, 0.3]; the columns beyond x = 0.5 lie off the old sheet.
  const double x0 = -0.3, x1 = 0.85;
  TriangleMesh fresh = MakeGridMesh(12, 7, [&](double u, double v) {
    return Bent(Eigen::Vector3d(x0 + (x1 - x0) * u, -0.3 + 0.6 * v, 0), r);
  });
  const MatrixX3d rest_material = MakeGridMesh(12, 7, [&](double u, double v) {
                                    return Eigen::Vector3d(x0 + (x1 - x0) * u, -0.3 + 0.6 * v, 0);
                                  }).V;
  TriangleMesh fresh_in_cam = fresh;
  fresh_in_cam.V = InCamera(fresh.V);
  const RestTransfer t =
      TransferRest(fresh_in_cam, CamFromWorld().Inverse(), old.F, InCamera(old_now), old.V);
  ASSERT_EQ(t.rest.rows(), fresh.V.rows());
  int carried = 0, beyond = 0;
  for (Eigen::Index v = 0; v < fresh.V.rows(); ++v) {
    const Eigen::Vector3d want = rest_material.row(v).transpose();
    if (want.x() <= 0.5 - 1e-9) {
      // On the old sheet: its flat rest, exactly (not the bent snapshot).
      EXPECT_NEAR((t.rest.row(v).transpose() - want).norm(), 0, 1e-3) << v;
      ++carried;
    } else {
      ++beyond;
    }
  }
  EXPECT_EQ(t.carried, carried);
  EXPECT_GT(beyond, 6);
  // Beyond the old sheet the snapshot's shape continues from the carried part: every edge keeps
  // its length, and the edge from the last carried column goes on in the rest's plane at first.
  for (int f = 0; f < fresh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = fresh.F(f, k), b = fresh.F(f, (k + 1) % 3);
      const double now = (fresh.V.row(a) - fresh.V.row(b)).norm();
      const double at_rest = (t.rest.row(a) - t.rest.row(b)).norm();
      EXPECT_NEAR(at_rest, now, 0.05 * now) << a << "-" << b;
    }
  // The snapshot as rest (nothing carried) where the old estimate is elsewhere.
  MatrixX3d far = InCamera(old_now);
  far.col(2).array() += 1.0;
  const RestTransfer none = TransferRest(fresh_in_cam, CamFromWorld().Inverse(), old.F, far, old.V);
  EXPECT_EQ(none.carried, 0);
  EXPECT_NEAR((none.rest - fresh.V).norm(), 0, 1e-9);
}

TEST(RestTransfer, ARigidlyMovedCopyComesBackToTheOldRestEverywhere) {
  const TriangleMesh old = Sheet();
  // The whole sheet moved rigidly (turned 20 deg about y, shifted): the estimate at rest shape.
  const Eigen::Matrix3d R(Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d shift(0.05, -0.02, 0.1);
  MatrixX3d old_now = old.V;
  for (Eigen::Index i = 0; i < old_now.rows(); ++i)
    old_now.row(i) = (R * old.V.row(i).transpose() + shift).transpose();
  TriangleMesh fresh = MakeGridMesh(10, 10, [&](double u, double v) {
    return Eigen::Vector3d(R * Eigen::Vector3d(0.95 * u - 0.3, 0.6 * v - 0.3, 0) + shift);
  });
  TriangleMesh fresh_in_cam = fresh;
  fresh_in_cam.V = InCamera(fresh.V);
  const RestTransfer t =
      TransferRest(fresh_in_cam, CamFromWorld().Inverse(), old.F, InCamera(old_now), old.V);
  EXPECT_EQ(t.carried, 80);  // the columns beyond x = 0.5 are not on the old sheet
  for (Eigen::Index v = 0; v < fresh.V.rows(); ++v) {
    const Eigen::Vector3d want = R.transpose() * (fresh.V.row(v).transpose() - shift);
    EXPECT_NEAR((t.rest.row(v).transpose() - want).norm(), 0, 1e-3) << v;
  }
}

}  // namespace
}  // namespace sdslam
