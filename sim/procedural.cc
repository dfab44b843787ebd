#include "sim/procedural.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/parallel_for.h"
#include "core/random.h"

namespace sdslam {

ValueNoise::ValueNoise(uint64_t seed, int lattice) : n_(lattice), values_(lattice * lattice) {
  Rng rng(seed);
  for (auto& v : values_) v = static_cast<float>(rng.Uniform(-1, 1));
}

double ValueNoise::Sample(double x, double y) const {
  const double fx = std::floor(x), fy = std::floor(y);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  auto at = [&](long i, long j) {
    i %= n_;
    j %= n_;
    if (i < 0) i += n_;
    if (j < 0) j += n_;
    return values_[j * n_ + i];
  };
  const long i = static_cast<long>(fx), j = static_cast<long>(fy);
  const double a = at(i, j), b = at(i + 1, j), c = at(i, j + 1), d = at(i + 1, j + 1);
  return (a * (1 - sx) + b * sx) * (1 - sy) + (c * (1 - sx) + d * sx) * sy;
}

double ValueNoise::Fbm(double x, double y, int octaves, double gain) const {
  double sum = 0, amp = 1, norm = 0, f = 1;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * Sample(x * f + 17.3 * o, y * f - 9.1 * o);
    norm += amp;
    amp *= gain;
    f *= 2.03;
  }
  return sum / norm;
}

namespace {

struct Bgr {
  double b, g, r;
};
Bgr Mix(const Bgr& a, const Bgr& b, double t) {
  return {a.b + (b.b - a.b) * t, a.g + (b.g - a.g) * t, a.r + (b.r - a.r) * t};
}
Bgr Scale(const Bgr& a, double s) { return {a.b * s, a.g * s, a.r * s}; }
double Smooth(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}
Bgr Hsv(double h, double s, double v) {  // h in [0,1)
  const double r = std::clamp(std::abs(h * 6 - 3) - 1, 0.0, 1.0);
  const double g = std::clamp(2 - std::abs(h * 6 - 2), 0.0, 1.0);
  const double b = std::clamp(2 - std::abs(h * 6 - 4), 0.0, 1.0);
  auto c = [&](double x) { return v * (1 - s + s * x); };
  return {c(b), c(g), c(r)};
}

struct Ring {
  double r0, r1;  // radii, fraction of the half-size
  int petals;     // angular repetitions
  int style;      // 0 petals, 1 zigzag band, 2 dotted band, 3 striped band
  Bgr fg, bg, line;
  double twist;
};

}  // namespace

cv::Mat MakeMandalaTexture(uint64_t seed, int size) {
  Rng rng(seed * 7919 + 11);
  // A palette of saturated colours with random hues.
  std::vector<Bgr> palette;
  const double base_hue = rng.Uniform();
  for (int k = 0; k < 7; ++k)
    palette.push_back(Hsv(std::fmod(base_hue + k * 0.137 + rng.Uniform(-0.03, 0.03), 1.0),
                          rng.Uniform(0.6, 1.0), rng.Uniform(0.55, 1.0)));
  std::vector<Ring> rings;
  double r = 0.04;
  while (r < 0.98) {
    Ring g;
    g.r0 = r;
    g.r1 = std::min(0.98, r + rng.Uniform(0.045, 0.11));
    const double mid = 0.5 * (g.r0 + g.r1);
    g.petals = std::max(6, static_cast<int>(std::round(mid * rng.Uniform(50, 110) / 2)) * 2);
    g.style = rng.UniformInt(0, 3);
    g.fg = palette[rng.UniformInt(0, 6)];
    g.bg = palette[rng.UniformInt(0, 6)];
    g.line = Scale(palette[rng.UniformInt(0, 6)], 0.25);
    g.twist = rng.Uniform(-0.6, 0.6);
    rings.push_back(g);
    r = g.r1;
  }
  const Bgr corner_a = palette[rng.UniformInt(0, 6)], corner_b = palette[rng.UniformInt(0, 6)];
  const ValueNoise noise(seed * 31 + 5);
  const double kPi = 3.14159265358979323846;

  cv::Mat img(size, size, CV_8UC3);
  ParallelFor(0, size, 2, [&](int y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size; ++x) {
      const double px = 2.0 * (x + 0.5) / size - 1, py = 2.0 * (y + 0.5) / size - 1;
      const double rad = std::sqrt(px * px + py * py);
      const double ang = std::atan2(py, px);
      Bgr c;
      const Ring* ring = nullptr;
      for (const auto& g : rings)
        if (rad >= g.r0 && rad < g.r1) {
          ring = &g;
          break;
        }
      if (rad < 0.04) {
        c = Mix(palette[0], palette[1], 0.5 + 0.5 * std::cos(rad * 300));
      } else if (ring) {
        const double t = (rad - ring->r0) / (ring->r1 - ring->r0);  // 0..1 across the ring
        const double a = ang * ring->petals / 2 + ring->twist * t * kPi;
        const double phase = 0.5 + 0.5 * std::cos(a * 2);  // 1 at petal centres
        double inside = 0;
        switch (ring->style) {
          case 0:
            inside = Smooth(0.02, -0.02, t - (0.15 + 0.8 * std::pow(phase, 0.7)));
            break;
          case 1:
            inside = Smooth(0.03, -0.03, std::abs(t - 0.5) - 0.45 * std::abs(std::sin(a)));
            break;
          case 2: {
            const double du = std::fmod(std::abs(a) / kPi * 2, 1.0) - 0.5, dv = (t - 0.5) * 1.2;
            inside = Smooth(0.02, -0.02, std::sqrt(du * du + dv * dv) - 0.32);
            break;
          }
          default:
            inside = Smooth(0.1, -0.1, std::sin(a * 3 + t * 12));
            break;
        }
        c = Mix(ring->bg, ring->fg, inside);
        // Fine radial hatching inside the petals and outlines at ring borders.
        c = Scale(c, 0.85 + 0.15 * std::cos(ang * ring->petals * 6 + t * 40));
        const double edge =
            std::min(t, 1 - t) * (ring->r1 - ring->r0) * size * 0.5;  // pixels to border
        if (edge < 2.5) c = Mix(ring->line, c, edge / 2.5);
        const double petal_edge = std::abs(inside - 0.5);
        if (petal_edge < 0.25) c = Mix(ring->line, c, 0.35 + 2.6 * petal_edge);
      } else {
        // Square background outside the circle: a lattice of small diamonds.
        const double s = 28.0;
        const double u = px * s, v = py * s;
        const double d = std::abs(u - std::round(u)) + std::abs(v - std::round(v));
        c = Mix(corner_a, corner_b, Smooth(0.42, 0.38, d));
        if (std::abs(d - 0.4) < 0.05) c = Scale(c, 0.3);
      }
      // Print irregularity: low-frequency colour variation and fine grain (seeded).
      const double n1 = noise.Fbm(px * 6, py * 6, 4), n2 = noise.Sample(px * 400, py * 400);
      c = Scale(c, 0.9 + 0.1 * n1 + 0.05 * n2);
      row[x] = cv::Vec3b(cv::saturate_cast<uchar>(c.b * 255), cv::saturate_cast<uchar>(c.g * 255),
                         cv::saturate_cast<uchar>(c.r * 255));
    }
  });
  return img;
}

cv::Mat MakeTissueTexture(uint64_t seed, int size) {
  const ValueNoise noise(seed * 131 + 3);
  const ValueNoise grain(seed * 977 + 1);
  cv::Mat img(size, size, CV_32FC3);
  ParallelFor(0, size, 2, [&](int y) {
    auto* row = img.ptr<cv::Vec3f>(y);
    for (int x = 0; x < size; ++x) {
      const double u = static_cast<double>(x) / size, v = static_cast<double>(y) / size;
      const double low = noise.Fbm(u * 5, v * 5, 4);         // broad colour variation
      const double mid = noise.Fbm(u * 30 + 40, v * 30, 3);  // mottling
      const double fine = grain.Fbm(u * 180, v * 180, 2);    // surface granularity (~1 mm)
      const double g = grain.Sample(u * 700 + 11, v * 700);  // fine grain
      const double shade = 1 + 0.10 * low + 0.08 * mid + 0.40 * fine + 0.12 * g;
      // Reddish pink tissue, BGR in [0,1].
      row[x] = cv::Vec3f(static_cast<float>((0.32 + 0.04 * mid) * shade),
                         static_cast<float>((0.36 + 0.03 * low) * shade),
                         static_cast<float>(0.78 * shade));
    }
  });
  // Faint vessels: branching random walks, darker and more purple, slightly blurred.
  Rng rng(seed * 4099 + 17);
  cv::Mat vessels(size, size, CV_32FC1, cv::Scalar(0));
  struct Branch {
    cv::Point2d p;
    double dir, width;
    int steps;
  };
  std::vector<Branch> stack;
  for (int k = 0; k < 9; ++k)
    stack.push_back({{rng.Uniform(0, size), rng.Uniform(0, size)},
                     rng.Uniform(0, 6.283),
                     size * rng.Uniform(0.003, 0.006),
                     160});
  for (int k = 0; k < 400; ++k)  // capillaries
    stack.push_back(
        {{rng.Uniform(0, size), rng.Uniform(0, size)}, rng.Uniform(0, 6.283), size * 0.0008, 30});
  int budget = 2000;
  while (!stack.empty() && budget-- > 0) {
    Branch b = stack.back();
    stack.pop_back();
    std::vector<cv::Point> pts;
    for (int s = 0; s < b.steps; ++s) {
      pts.push_back(cv::Point(static_cast<int>(b.p.x), static_cast<int>(b.p.y)));
      b.dir += rng.Uniform(-0.25, 0.25);
      b.p += cv::Point2d(std::cos(b.dir), std::sin(b.dir)) * (size * 0.003);
      if (rng.Uniform() < 0.02 && b.width > 1.0)
        stack.push_back(
            {b.p, b.dir + (rng.Uniform() < 0.5 ? -0.7 : 0.7), b.width * 0.65, b.steps / 2});
    }
    cv::polylines(vessels, pts, false, cv::Scalar(1.0),
                  std::max(1, static_cast<int>(std::round(b.width))), cv::LINE_AA);
  }
  cv::GaussianBlur(vessels, vessels, cv::Size(0, 0), size * 0.0015 + 0.5);
  ParallelFor(0, size, 2, [&](int y) {
    auto* row = img.ptr<cv::Vec3f>(y);
    const float* vr = vessels.ptr<float>(y);
    for (int x = 0; x < size; ++x) {
      const float a = 0.4f * std::min(1.0f, vr[x]);
      row[x] = row[x] * (1 - a) + cv::Vec3f(0.30f, 0.12f, 0.42f) * a;
    }
  });
  cv::Mat out;
  img.convertTo(out, CV_8UC3, 255.0);
  return out;
}

cv::Mat MakeCoveredLensImage(uint64_t seed, int width, int height) {
  const ValueNoise noise(seed * 71 + 29);
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      const double n = noise.Fbm(x * 3.0 / width, y * 3.0 / width, 2);
      const double s = 0.6 + 0.25 * n;
      row[x] = cv::Vec3b(cv::saturate_cast<uchar>(20 * s), cv::saturate_cast<uchar>(18 * s),
                         cv::saturate_cast<uchar>(70 * s));
    }
  }
  return img;
}

}  // namespace sdslam
