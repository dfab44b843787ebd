#include <algorithm>
#include <cmath>

#include "core/enum_names.h"
#include "core/random.h"
#include "sim/procedural.h"
#include "sim/scene.h"

namespace sdslam {

const char* LostModeName(LostMode m) { return m == LostMode::kPullout ? "pullout" : "cover"; }

bool ParseLostMode(const std::string& s, LostMode* m) {
  return ParseByName(s, {LostMode::kCover, LostMode::kPullout}, LostModeName, m);
}

namespace {

constexpr double kPi = 3.14159265358979323846;

double SmoothStep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Catmull-Rom interpolation through uniformly spaced knots over [0, 1].
Eigen::Vector3d CatmullRom(const std::vector<Eigen::Vector3d>& knots, double tau) {
  const int n = static_cast<int>(knots.size());
  const double x = std::clamp(tau, 0.0, 1.0) * (n - 1);
  const int i = std::min(static_cast<int>(x), n - 2);
  const double t = x - i;
  const Eigen::Vector3d& p0 = knots[std::max(i - 1, 0)];
  const Eigen::Vector3d& p1 = knots[i];
  const Eigen::Vector3d& p2 = knots[i + 1];
  const Eigen::Vector3d& p3 = knots[std::min(i + 2, n - 1)];
  return 0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t +
                (-p0 + 3 * p1 - 3 * p2 + p3) * t * t * t);
}

Rigid3d LookWithRoll(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double roll_rad) {
  const Eigen::Vector3d down(std::sin(roll_rad), std::cos(roll_rad), 0);
  return LookAt(eye, target, down);
}

// ---------------------------------------------------------------------------------------
// mandala: a hanging 1 m x 1 m cloth in the world plane z = 0 (x right, y down), seen from
// z < 0. Deformation: an isometric travelling wave (the cloth bends like paper along one
// direction: a developable surface whose rest lengths along and across the wave are kept),
// optionally plus a stretching wave (non-isometric) of relative weight `stretch`.
class MandalaScene : public Scene {
 public:
  explicit MandalaScene(const SceneParams& p) : p_(p) {
    Rng rng(p.seed * 1000003 + 1);
    static const double kAmplitude[5] = {0, 0.0125, 0.025, 0.0375, 0.05};
    static const double kWavelength[5] = {0.5, 0.48, 0.44, 0.40, 0.36};
    static const double kSpeed[5] = {0, 0.06, 0.10, 0.15, 0.20};
    amplitude_ = kAmplitude[p.level];
    wavelength_ = kWavelength[p.level];
    speed_ = kSpeed[p.level];
    direction_ = rng.Uniform(-25, 25) * kPi / 180;
    phase_ = rng.Uniform(0, 2 * kPi);
    stretch_dir_ = direction_ + rng.Uniform(50, 70) * kPi / 180;
    stretch_phase_ = rng.Uniform(0, 2 * kPi);
    cam_phase_[0] = rng.Uniform(-0.3, 0.3);
    cam_phase_[1] = rng.Uniform(0, 2 * kPi);
    cam_phase_[2] = rng.Uniform(0, 2 * kPi);
    cam_phase_[3] = rng.Uniform(0, 2 * kPi);
    theta0_ = SlopeForAmplitude(amplitude_, 2 * kPi / wavelength_);
    nx_ = ny_ = p.grid > 0 ? p.grid : 101;
    rest_ = MakeGridMesh(nx_, ny_,
                         [](double u, double v) { return Eigen::Vector3d(u - 0.5, v - 0.5, 0); });
    texture_ = p.texture.empty() ? MakeMandalaTexture(p.seed, 2048) : p.texture;
  }

  void Deform(double t, MatrixX3d* V) const override {
    *V = rest_.V;
    if (p_.level == 0) return;  // rigid: exactly the rest positions
    const double ramp = SmoothStep(0, kRampSeconds, t);
    const double k = 2 * kPi / wavelength_, omega = k * speed_;
    const double theta = theta0_ * ramp;
    // Profile of the isometric wave along s: X(s) = int cos(th), Z(s) = int sin(th),
    // th(s) = theta sin(k s - omega t + phase); tabulated and integrated with Simpson steps.
    const double s_max = 0.75;  // covers the cloth's extent along any direction
    const int n = kTable;
    const double h = 2 * s_max / (n - 1);
    std::vector<double> X(n), Z(n);
    auto th = [&](double s) { return theta * std::sin(k * s - omega * t + phase_); };
    const int mid = (n - 1) / 2;  // s = 0: the cloth's centre line stays put in-plane
    X[mid] = 0;
    Z[mid] = 0;
    for (int i = mid + 1; i < n; ++i) {
      const double s0 = -s_max + (i - 1) * h, s1 = s0 + h, sm = s0 + 0.5 * h;
      X[i] = X[i - 1] + h / 6 * (std::cos(th(s0)) + 4 * std::cos(th(sm)) + std::cos(th(s1)));
      Z[i] = Z[i - 1] + h / 6 * (std::sin(th(s0)) + 4 * std::sin(th(sm)) + std::sin(th(s1)));
    }
    for (int i = mid - 1; i >= 0; --i) {
      const double s1 = -s_max + (i + 1) * h, s0 = s1 - h, sm = s0 + 0.5 * h;
      X[i] = X[i + 1] - h / 6 * (std::cos(th(s0)) + 4 * std::cos(th(sm)) + std::cos(th(s1)));
      Z[i] = Z[i + 1] - h / 6 * (std::sin(th(s0)) + 4 * std::sin(th(sm)) + std::sin(th(s1)));
    }
    // Remove the mean height over one wavelength around the centre so the cloth does not drift.
    double zmean = 0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      const double s = -s_max + i * h;
      if (std::abs(s) <= 0.5 * wavelength_) {
        zmean += Z[i];
        ++count;
      }
    }
    zmean /= count;
    const Eigen::Vector2d d(std::cos(direction_), std::sin(direction_)), dp(-d.y(), d.x());
    const double ks = k / 0.7, omega_s = ks * speed_;
    const Eigen::Vector2d d2(std::cos(stretch_dir_), std::sin(stretch_dir_));
    for (Eigen::Index i = 0; i < V->rows(); ++i) {
      const Eigen::Vector2d xy(rest_.V(i, 0), rest_.V(i, 1));
      const double s = d.dot(xy), q = dp.dot(xy);
      const double f = (s + s_max) / h;
      const int j = std::clamp(static_cast<int>(f), 0, n - 2);
      const double a = f - j;
      // Cubic-accurate interpolation: linear in the table plus the curvature correction is
      // below 1e-7 m at this spacing; plain linear is enough and keeps it simple.
      const double Xs = X[j] * (1 - a) + X[j + 1] * a;
      const double Zs = Z[j] * (1 - a) + Z[j + 1] * a - zmean;
      double z = Zs;
      if (p_.stretch > 0)
        z += p_.stretch * amplitude_ * ramp *
             std::sin(ks * d2.dot(xy) - omega_s * t + stretch_phase_);
      const Eigen::Vector2d pxy = d * Xs + dp * q;
      V->row(i) << pxy.x(), pxy.y(), z;
    }
  }

  Rigid3d WorldFromCam(double t) const override {
    // Sideways exploration with some rotation: the camera sweeps +-0.18 m in x, +-0.08 m in y,
    // at 0.63..0.87 m, looking at a point that lags behind, with a few degrees of roll.
    const double x = 0.18 * std::sin(2 * kPi * t / 12.0 + cam_phase_[0]);
    const double y = 0.08 * std::sin(2 * kPi * t / 8.0 + cam_phase_[1]);
    const double dist = 0.75 + 0.12 * std::sin(2 * kPi * t / 9.0 + cam_phase_[2]);
    const Eigen::Vector3d eye(x, y, -dist);
    const Eigen::Vector3d target(0.45 * x, 0.45 * y, 0);
    const double roll = 5 * kPi / 180 * std::sin(2 * kPi * t / 7.0 + cam_phase_[3]);
    return LookWithRoll(eye, target, roll);
  }

  CameraLight Light(double /*t*/, const Rigid3d& world_from_cam) const override {
    // A lamp fixed in the room, 2 m in front of the cloth: nearly uniform illumination.
    CameraLight l;
    const Eigen::Vector3d lamp(0.3, -1.0, -1.8);
    l.position_in_cam = (world_from_cam.Inverse() * lamp).cast<float>();
    l.intensity = 0.85f;
    l.reference_distance = static_cast<float>(lamp.norm());
    l.spot_exponent = 0;
    l.ambient = 0.25f;
    return l;
  }

  Material SurfaceMaterial() const override {
    Material m;
    m.specular = 0.04f;
    m.shininess = 8;
    return m;
  }
  double SurfaceDistance(double t) const override { return -WorldFromCam(t).translation.z(); }
  double ToolScale() const override { return 0.015; }

  void Describe(YamlWriter* y) const override {
    y->BeginMap("surface");
    y->Value("kind", "hanging cloth, world plane z = 0, x right, y down, seen from z < 0");
    y->Value("width_m", 1.0);
    y->Value("height_m", 1.0);
    y->Ints("grid", {nx_, ny_});
    y->Value("texture", p_.texture.empty() ? "procedural mandala (seeded)" : "user image");
    y->EndMap();
    y->BeginMap("deformation");
    y->Value("model", p_.level == 0 ? "rigid" : "isometric travelling wave (developable)");
    y->Value("level", p_.level);
    y->Value("amplitude_m", amplitude_);
    y->Value("wavelength_m", wavelength_);
    y->Value("speed_mps", speed_);
    y->Value("frequency_hz", speed_ / wavelength_);
    y->Value("direction_deg", direction_ * 180 / kPi);
    y->Value("max_slope_rad", theta0_);
    y->Value("ramp_in_s", kRampSeconds);
    y->Value("stretch", p_.stretch);
    if (p_.stretch > 0) {
      y->Value("stretch_wave_amplitude_m", p_.stretch * amplitude_);
      y->Value("stretch_wave_wavelength_m", wavelength_ * 0.7);
      y->Value("stretch_wave_direction_deg", stretch_dir_ * 180 / kPi);
    }
    y->EndMap();
    y->BeginMap("camera_path");
    y->Value("kind", "sideways sweep with roll, looking at a lagging point on the cloth");
    y->Value("x_amplitude_m", 0.18);
    y->Value("y_amplitude_m", 0.08);
    y->Value("distance_min_m", 0.63);
    y->Value("distance_max_m", 0.87);
    y->Value("roll_amplitude_deg", 5.0);
    y->EndMap();
  }

 private:
  static constexpr int kTable = 3001;
  static constexpr double kRampSeconds = 1.0;

  // The slope amplitude whose isometric profile has half peak-to-peak height `amp`.
  static double SlopeForAmplitude(double amp, double k) {
    if (amp <= 0) return 0;
    auto height = [&](double th0) {  // (max - min)/2 of Z over one wavelength
      const int n = 2000;
      double z = 0, zmin = 0, zmax = 0;
      const double h = 2 * kPi / k / n;
      for (int i = 0; i < n; ++i) {
        z += h * std::sin(th0 * std::sin(k * (i + 0.5) * h));
        zmin = std::min(zmin, z);
        zmax = std::max(zmax, z);
      }
      return 0.5 * (zmax - zmin);
    };
    double lo = 0, hi = 1.5;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (height(mid) < amp ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

  SceneParams p_;
  double amplitude_, wavelength_, speed_, direction_, phase_, theta0_;
  double stretch_dir_, stretch_phase_;
  double cam_phase_[4];
};

// ---------------------------------------------------------------------------------------
// Tissue scenes (organ, heart, exploration): a smooth bumpy surface z = -h(x, y) around the
// world plane z = 0, seen from z < 0 at a few centimetres, lit by a light on the endoscope.
struct Bump {
  Eigen::Vector2d centre;
  double height, sigma;
};

class TissueScene : public Scene {
 public:
  enum Kind { kOrgan, kHeart, kExploration };

  TissueScene(Kind kind, const SceneParams& p) : kind_(kind), p_(p), relief_(p.seed * 5003 + 7) {
    Rng rng(p.seed * 7777 + static_cast<uint64_t>(kind) * 13 + 5);
    switch (kind) {
      case kOrgan:
        width_ = 0.24;
        height_ = 0.18;
        break;
      case kHeart:
        width_ = 0.16;
        height_ = 0.12;
        break;
      case kExploration:
        width_ = 0.42;
        height_ = 0.22;
        break;
    }
    const int nbumps = kind == kExploration ? 14 : 7;
    for (int i = 0; i < nbumps; ++i)
      bumps_.push_back({{rng.Uniform(-0.5, 0.5) * width_, rng.Uniform(-0.5, 0.5) * height_},
                        rng.Uniform(-0.006, 0.009),
                        rng.Uniform(0.015, 0.04)});
    if (kind == kHeart) bumps_.push_back({{0, 0}, 0.018, 0.04});  // the heart's dome
    // Deformation: breathing (organ, exploration) or beating (heart).
    static const double kBreath[5] = {0, 0.001, 0.002, 0.003, 0.004};
    static const double kBeat[5] = {0, 0.001, 0.002, 0.003, 0.004};
    amplitude_ = kind == kHeart ? kBeat[p.level] : kBreath[p.level];
    period_ = kind == kHeart ? 1.0 / 1.2 : 4.0;
    centre_ = {rng.Uniform(-0.2, 0.2) * width_, rng.Uniform(-0.2, 0.2) * height_};
    if (kind == kHeart) centre_ = {0, 0};
    sigma_ = kind == kHeart ? 0.035 : 0.06;
    for (double& ph : cam_phase_) ph = rng.Uniform(0, 2 * kPi);
    const double spacing = kind == kExploration ? 0.003 : 0.0022;
    const double longer = std::max(width_, height_);
    const int nlong = p.grid > 0 ? p.grid : static_cast<int>(std::round(longer / spacing)) + 1;
    nx_ = width_ >= height_
              ? nlong
              : std::max(2, static_cast<int>(std::round((nlong - 1) * width_ / height_)) + 1);
    ny_ = width_ >= height_
              ? std::max(2, static_cast<int>(std::round((nlong - 1) * height_ / width_)) + 1)
              : nlong;
    rest_ = MakeGridMesh(nx_, ny_, [&](double u, double v) {
      const double x = (u - 0.5) * width_, y = (v - 0.5) * height_;
      return Eigen::Vector3d(x, y, -Height(x, y));
    });
    // Deformations displace along the normals of the smooth shape (without the micro-relief),
    // so that neighbouring vertices move together.
    const TriangleMesh smooth = MakeGridMesh(nx_, ny_, [&](double u, double v) {
      const double x = (u - 0.5) * width_, y = (v - 0.5) * height_;
      return Eigen::Vector3d(x, y, -BaseHeight(x, y));
    });
    rest_normals_ = VertexNormals(smooth.V, smooth.F);
    texture_ = p.texture.empty() ? MakeTissueTexture(p.seed, 2048) : p.texture;
    if (kind == kExploration) {
      const int n = p.frames;
      lost_begin_ = static_cast<int>(std::round(0.42 * n));
      lost_end_ = static_cast<int>(std::round(0.52 * n));
    }
  }

  double Height(double x, double y) const {
    // Micro-relief (~1 cm features, 0.5 mm): breaks the specular highlight into wet spots.
    return BaseHeight(x, y) + kReliefAmplitude * relief_.Fbm(x / kReliefScale, y / kReliefScale, 3);
  }

  double BaseHeight(double x, double y) const {
    double h = 0;
    for (const auto& b : bumps_) {
      const double d2 = (Eigen::Vector2d(x, y) - b.centre).squaredNorm();
      h += b.height * std::exp(-0.5 * d2 / (b.sigma * b.sigma));
    }
    return h;
  }

  // The deformation's time profile: 0 at t = 0, peaks at 1.
  double Pulse(double t) const {
    const double c = 0.5 - 0.5 * std::cos(2 * kPi * t / period_);
    if (kind_ != kHeart) return c;
    return std::pow(c, 1.5);  // sharper systole
  }

  void Deform(double t, MatrixX3d* V) const override {
    *V = rest_.V;
    if (amplitude_ == 0) return;
    const double a = amplitude_ * Pulse(t);
    for (Eigen::Index i = 0; i < V->rows(); ++i) {
      const Eigen::Vector2d xy(rest_.V(i, 0), rest_.V(i, 1));
      const Eigen::Vector2d r = xy - centre_;
      const double g = std::exp(-0.5 * r.squaredNorm() / (sigma_ * sigma_));
      // Bulge along the rest normal (towards the camera: normals face -z).
      Eigen::Vector3d dv = rest_normals_.row(i).transpose() * (a * g);
      if (kind_ == kHeart) {
        // Beating is not isometric: the dome also expands in-plane (radial stretch).
        dv.x() += 0.6 * a * g * r.x() / sigma_;
        dv.y() += 0.6 * a * g * r.y() / sigma_;
      }
      V->row(i) += dv.transpose();
    }
  }

  Rigid3d WorldFromCam(double t) const override {
    const double T = p_.frames / p_.fps;
    Eigen::Vector3d eye = Eigen::Vector3d::Zero(), target = Eigen::Vector3d::UnitZ();
    double roll = 0;
    switch (kind_) {
      case kOrgan: {
        // Approaches to 4.5 cm and backs off to 9.5 cm (a 12 s cycle: at most 0.6 % scale
        // change a frame) while moving sideways.
        const double dist =
            0.07 - 0.025 * std::cos(2 * kPi * t / kApproachPeriod + 0.3 * cam_phase_[0]);
        const double x = 0.03 * std::sin(2 * kPi * t / 10.0 + cam_phase_[1]);
        const double y = 0.02 * std::sin(2 * kPi * t / 7.0 + cam_phase_[2]);
        eye = {x, y, -dist - Height(x, y)};
        target = {0.6 * x, 0.6 * y, -Height(0.6 * x, 0.6 * y)};
        roll = 0.1 * std::sin(2 * kPi * t / 9.0 + cam_phase_[3]);
        break;
      }
      case kHeart: {
        // Almost static: 1 mm tremor.
        const double x = 0.001 * std::sin(2 * kPi * t / 3.1 + cam_phase_[0]);
        const double y = 0.001 * std::sin(2 * kPi * t / 2.3 + cam_phase_[1]);
        eye = {0.01 + x, -0.005 + y, -0.08};
        target = {0.004, 0, 0};
        roll = 0.01 * std::sin(2 * kPi * t / 4.0 + cam_phase_[2]);
        break;
      }
      case kExploration: {
        // Explore left to right, lose the view (lens covered / pulled out), come back over
        // already-seen tissue. Knots in normalised time.
        const double tau = T > 0 ? t / T : 0;
        static const std::vector<Eigen::Vector3d> knots = {
            {-0.14, 0.00, 0.070}, {-0.08, 0.02, 0.065},  {-0.02, -0.02, 0.075},
            {0.04, 0.01, 0.070},  {0.10, -0.01, 0.068},  {0.02, 0.00, 0.080},
            {-0.08, 0.01, 0.075}, {-0.12, -0.01, 0.068}, {-0.06, 0.02, 0.072},
            {0.00, 0.00, 0.070},  {0.04, -0.02, 0.066}};
        Eigen::Vector3d k = CatmullRom(knots, tau);
        if (p_.lost_mode == LostMode::kPullout && LostAt(tau)) {
          const double f = (tau - 0.42) / 0.10;
          k.z() += 0.25 * std::sin(kPi * f);  // pulled out to ~0.3 m and back
        }
        eye = {k.x(), k.y(), -k.z() - Height(k.x(), k.y())};
        target = {k.x() + 0.01, k.y(), -Height(k.x() + 0.01, k.y())};
        roll = 0.15 * std::sin(2 * kPi * tau * 2 + cam_phase_[0]);
        break;
      }
    }
    return LookWithRoll(eye, target, roll);
  }

  bool LostAt(double tau) const { return tau >= 0.42 && tau < 0.52; }

  CameraLight Light(double /*t*/, const Rigid3d& /*world_from_cam*/) const override {
    // The endoscope's light, 3 mm beside the lens: a spot with inverse-square falloff,
    // so a surface point brightens strongly as the camera approaches.
    CameraLight l;
    l.position_in_cam = Eigen::Vector3f(0.003f, -0.002f, 0.0f);
    l.reference_distance = 0.05f;
    l.intensity = 1.1f;
    l.spot_exponent = 1.5f;
    l.ambient = 0.02f;
    return l;
  }

  Material SurfaceMaterial() const override {
    Material m;
    m.specular = 0.8f;  // wet tissue: sharp, bright highlights
    m.shininess = 250;
    return m;
  }

  double SurfaceDistance(double t) const override {
    const Rigid3d T = WorldFromCam(t);
    return -T.translation.z() - Height(T.translation.x(), T.translation.y());
  }
  double ToolScale() const override { return 0.0025; }

  bool LensCovered(int frame) const override {
    return kind_ == kExploration && p_.lost_mode == LostMode::kCover && frame >= lost_begin_ &&
           frame < lost_end_;
  }

  void Describe(YamlWriter* y) const override {
    y->BeginMap("surface");
    y->Value("kind", "smooth bumpy tissue z = -h(x, y), seen from z < 0");
    y->Value("width_m", width_);
    y->Value("height_m", height_);
    y->Ints("grid", {nx_, ny_});
    y->Value("bumps", static_cast<int>(bumps_.size()));
    y->Value("texture", p_.texture.empty() ? "procedural tissue (seeded): reddish, faint vessels"
                                           : "user image");
    y->EndMap();
    y->BeginMap("deformation");
    y->Value("model", amplitude_ == 0 ? "rigid"
                      : kind_ == kHeart
                          ? "beating: periodic bulge with in-plane radial stretch (non-isometric)"
                          : "breathing: slow periodic bulge along the normal");
    y->Value("level", p_.level);
    y->Value("amplitude_m", amplitude_);
    y->Value("period_s", period_);
    y->Value("wavelength_m", 2 * sigma_);
    y->Value("speed_mps", 2 * kPi * amplitude_ / period_);
    y->Numbers("centre_m", {centre_.x(), centre_.y()});
    y->Value("sigma_m", sigma_);
    y->EndMap();
    y->BeginMap("camera_path");
    switch (kind_) {
      case kOrgan:
        y->Value("kind", "approach and retreat while moving sideways");
        y->Value("approach_period_s", kApproachPeriod);
        y->Value("distance_min_m", 0.045);
        y->Value("distance_max_m", 0.095);
        break;
      case kHeart:
        y->Value("kind", "almost static (1 mm tremor)");
        y->Value("distance_m", 0.08);
        break;
      case kExploration:
        y->Value("kind", "explore left to right, lose the view, return over seen tissue");
        y->Value("lost_mode", LostModeName(p_.lost_mode));
        y->Ints("lost_frames", {lost_begin_, lost_end_});
        y->Value("lost_frames_note", "[first, end): frames first .. end-1 show nothing usable");
        break;
    }
    y->EndMap();
  }

 private:
  Kind kind_;
  SceneParams p_;
  double width_ = 0, height_ = 0;
  std::vector<Bump> bumps_;
  double amplitude_ = 0, period_ = 1, sigma_ = 0.05;
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
  double cam_phase_[4] = {0, 0, 0, 0};
  MatrixX3d rest_normals_;
  int lost_begin_ = 0, lost_end_ = 0;
  ValueNoise relief_;
  static constexpr double kReliefAmplitude = 0.0005, kReliefScale = 0.012;
  static constexpr double kApproachPeriod = 12.0;  // organ: seconds per approach-retreat cycle
};

}  // namespace

const std::vector<SceneInfo>& ListScenes() {
  static const std::vector<SceneInfo> kScenes = {
      {"mandala",
       "1 m hanging cloth with a colourful print, travelling waves (level 0 rigid .. 4 "
       "aggressive), camera at 0.6-0.9 m",
       0, 2, 600},
      {"organ",
       "low-texture wet tissue at 4-10 cm, light on the endoscope (brightness changes > 2x), "
       "gentle breathing",
       0, 2, 1500},
      {"heart",
       "beating tissue (periodic, non-isometric), almost static camera, a surgical tool enters and "
       "leaves",
       1, 2, 800},
      {"exploration",
       "long exploration over tissue, the view is lost for a stretch, then returns over seen "
       "tissue",
       0, 1, 2400},
  };
  return kScenes;
}

const SceneInfo* FindScene(const std::string& name) {
  for (const auto& s : ListScenes())
    if (s.name == name) return &s;
  return nullptr;
}

std::unique_ptr<Scene> MakeScene(const std::string& name, const SceneParams& params) {
  if (name == "mandala") return std::make_unique<MandalaScene>(params);
  if (name == "organ") return std::make_unique<TissueScene>(TissueScene::kOrgan, params);
  if (name == "heart") return std::make_unique<TissueScene>(TissueScene::kHeart, params);
  if (name == "exploration")
    return std::make_unique<TissueScene>(TissueScene::kExploration, params);
  return nullptr;
}

}  // namespace sdslam
