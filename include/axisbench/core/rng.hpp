#pragma once
// Seeded random numbers whose sequence is fixed by this code alone (not by the standard
// library's distributions), so a seed gives the same numbers on every build and platform.

#include <cstdint>

#include <Eigen/Core>

namespace axisbench::core {

// xoshiro256** seeded through splitmix64.
class Rng {
 public:
  explicit Rng(uint64_t seed);

  // The generator of episode `index` of a run seeded `seed`: depends on (seed, index) only.
  static Rng ForEpisode(uint64_t seed, uint64_t index);

  uint64_t NextU64();
  double Uniform();                        // [0, 1)
  double Uniform(double lo, double hi);    // [lo, hi)
  int UniformInt(int lo, int hi);          // [lo, hi], inclusive
  double Normal();                         // standard normal (Box–Muller)
  double Normal(double mean, double stddev);
  Eigen::Vector3d UnitVector();            // uniform on the sphere

 private:
  uint64_t s_[4];
};

}  // namespace axisbench::core
