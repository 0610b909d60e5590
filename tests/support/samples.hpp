/// @file
/// @brief Edge-case sample sets shared by the property tests.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

namespace nav4d::test {

/// Speeds as fractions of c that every Lorentz test covers: 0, 1e-12, 1e-4, ... 0.999999.
inline std::vector<double> beta_samples() { return {0.0, 1e-12, 1e-8, 1e-4, 0.01, 0.3, 0.5, 0.9, 0.99, 0.999999}; }

/// Unit directions: the axes, a diagonal and a few fixed-seed random ones.
inline std::vector<Eigen::Vector3d> direction_samples() {
  std::vector<Eigen::Vector3d> out = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                      Eigen::Vector3d(1, 1, 1).normalized(),
                                      Eigen::Vector3d(-0.3, 0.9, -0.2).normalized()};
  std::mt19937 rng{1234};
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 5; ++i) out.emplace_back(Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized());
  return out;
}

/// Angles that every rotation test covers.
inline std::vector<double> angle_samples() {
  return {0.0, 1e-8, -1e-8, 0.3, -1.2, 1.5707963, 2.5, -3.0, 3.14159265358979};
}

}  // namespace nav4d::test
