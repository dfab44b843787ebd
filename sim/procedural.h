// Procedural images for the generator: value-noise fBm, the mandala print and the tissue
// texture. Pure functions of their parameters and seed.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace sdslam {

// Smooth value noise on a periodic lattice, fBm over `octaves`, values roughly in [-1, 1].
class ValueNoise {
 public:
  explicit ValueNoise(uint64_t seed, int lattice = 256);
  double Sample(double x, double y) const;  // one octave, lattice spacing 1
  double Fbm(double x, double y, int octaves, double gain = 0.5) const;

 private:
  int n_;
  std::vector<float> values_;
};

// A colourful, high-texture mandala-like print (BGR, size x size): rings of petals,
// outlines, dots and fine ornaments over a patterned square background.
cv::Mat MakeMandalaTexture(uint64_t seed, int size);

// Low-texture tissue (BGR): reddish, smooth colour variation, faint branching vessels.
cv::Mat MakeTissueTexture(uint64_t seed, int size);

// What a covered lens sees: a dark reddish, defocused field.
cv::Mat MakeCoveredLensImage(uint64_t seed, int width, int height);

}  // namespace sdslam
