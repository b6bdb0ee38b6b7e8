#include "bench_cones.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "common/random.hpp"

namespace cfid::bench {
namespace {

constexpr double kMu = 0.3;
constexpr std::uint64_t kSeed = 20240611;
constexpr double kCubeSide = 10.0;       // cm: points in [-5, 5]^3
constexpr double kMaxNormalTilt = 60.0;  // degrees from +z

}  // namespace

ContactFormation RandomFormation(int contacts, int sides) {
  internal::RandomStream random(kSeed);
  const double min_cos = std::cos(kMaxNormalTilt * M_PI / 180.0);
  std::vector<Contact> list;
  for (int j = 0; j < contacts; ++j) {
    Contact c;
    c.type = ContactType::kB;
    const double h = kCubeSide / 2.0;
    const double x = random.Uniform(-h, h);
    const double y = random.Uniform(-h, h);
    const double z = random.Uniform(-h, h);
    c.point = Vector3(x, y, z);
    const double cos_theta = random.Uniform(min_cos, 1.0);  // uniform area on the cap
    const double phi = random.Uniform(0.0, 2.0 * M_PI);
    const double sin_theta = std::sqrt(1.0 - cos_theta * cos_theta);
    c.normal = Vector3(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta).normalized();
    c.mu = kMu;
    c.pyramid_sides = sides;
    list.push_back(c);
  }
  return ContactFormation("random-" + std::to_string(contacts) + "-m" + std::to_string(sides),
                          std::move(list));
}

ContactFormation PaperFaceFace() {
  const double corners[4][2] = {{1.25, 4.12}, {1.25, -4.12}, {-1.25, -4.12}, {-1.25, 4.12}};
  std::vector<Contact> contacts;
  for (const auto& xy : corners) {
    Contact c;
    c.type = ContactType::kB;
    c.point = Vector3(xy[0], xy[1], -5.0);
    c.normal = Vector3::UnitZ();
    c.mu = kMu;
    c.pyramid_sides = 8;
    contacts.push_back(c);
  }
  return ContactFormation("paper-face-face", std::move(contacts));
}

MonteCarloSet InteriorReadings(const SpanForm& span, Eigen::Index count, std::uint64_t seed) {
  internal::RandomStream random(seed);
  const Eigen::Index K = span.generators.cols();
  Eigen::Matrix<double, 6, Eigen::Dynamic> readings(6, count);
  Eigen::VectorXd c(K);
  for (Eigen::Index s = 0; s < count; ++s) {
    for (Eigen::Index k = 0; k < K; ++k) c[k] = random.Uniform();
    readings.col(s) = -(span.generators * c);
  }
  return MonteCarloSet::FromSamples(readings);
}

}  // namespace cfid::bench
