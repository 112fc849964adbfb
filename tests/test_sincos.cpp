// The rotations' cosines and sines (geometry/sincos.hpp): within 1 ulp of the
// exact values (long double as the reference) from tiny to large angles, the
// same bits wherever an angle sits in its group of four, and so the same
// world-frame vertices however a run of particles is cut (the threads'
// blocks).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "geometry/sincos.hpp"
#include "geometry/spheropolygon.hpp"
#include "shapes.hpp"
#include "system/particles.hpp"

using namespace sprat;

namespace {

// |x − exact| in units of the last place of the double nearest the exact value.
double ulps(double x, long double exact) {
  const double nearest = static_cast<double>(exact);
  const double ulp = std::nextafter(std::fabs(nearest), INFINITY) - std::fabs(nearest);
  return static_cast<double>(std::fabs(static_cast<long double>(x) - exact) / ulp);
}

std::vector<double> sweep_of_angles() {
  std::vector<double> a = {0.0, -0.0, 1e-300, 1e-8, -3e-5, 0.5, 0.7853981633974483, 1.5707963267948966,
                           3.141592653589793, -6.283185307179586};
  for (int k = 0; k < 4000; ++k) {  // |θ| from 1e-6 to 1e5 rad, both signs, irrational steps
    const double t = std::pow(10.0, -6.0 + 11.0 * k / 4000.0) * (k % 2 ? -1.0 : 1.0);
    a.push_back(t * (1.0 + 0.3819660112501051 * std::sin(1.0 * k)));
  }
  return a;
}

}  // namespace

TEST(Sincos, WithinOneUlpOfTheExactValues) {
  const std::vector<double> a = sweep_of_angles();
  double worst_c = 0, worst_s = 0;
  for (std::size_t i = 0; i < a.size(); i += sincos_width) {
    const std::size_t n = std::min(sincos_width, a.size() - i);
    double c[sincos_width], s[sincos_width];
    sincos_group(a.data() + i, n, c, s);
    for (std::size_t k = 0; k < n; ++k) {
      const long double x = a[i + k];
      worst_c = std::max(worst_c, ulps(c[k], std::cos(x)));
      if (a[i + k] != 0) worst_s = std::max(worst_s, ulps(s[k], std::sin(x)));
      else EXPECT_EQ(s[k], 0.0);
    }
  }
  std::printf("worst error over %zu angles: cos %.2f ulp, sin %.2f ulp\n", a.size(), worst_c, worst_s);
  EXPECT_LE(worst_c, 1.0);
  EXPECT_LE(worst_s, 1.0);
}

TEST(Sincos, AnAnglesBitsDoNotDependOnItsGroup) {
  const std::vector<double> a = sweep_of_angles();
  for (std::size_t i = 0; i + sincos_width <= a.size(); i += 7) {
    double c1, s1;
    sincos_group(&a[i], 1, &c1, &s1);
    for (std::size_t lane = 0; lane < sincos_width; ++lane) {  // a[i] at every lane, among other angles
      double group[sincos_width], c[sincos_width], s[sincos_width];
      for (std::size_t k = 0; k < sincos_width; ++k) group[k] = a[(i + 1 + 13 * k) % a.size()];
      group[lane] = a[i];
      sincos_group(group, sincos_width, c, s);
      ASSERT_EQ(c[lane], c1) << "angle " << a[i] << " lane " << lane;
      ASSERT_EQ(s[lane], s1) << "angle " << a[i] << " lane " << lane;
    }
  }
}

TEST(Sincos, WorldVerticesDoNotDependOnHowTheRunIsCut) {
  Particles P;
  for (int i = 0; i < 23; ++i)
    P.add(Spheropolygon::from_world(test::regular_polygon(3 + i % 5, 1.0, Vec2(3.0 * i, 0.5 * i)), 0.1), 1.0);
  for (std::size_t i = 0; i < P.size(); ++i) P.angle[i] = 0.37 * std::pow(-1.7, static_cast<double>(i % 9));
  P.update_world_vertices();
  std::vector<Vec2> whole;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (const Vec2& v : P.world_vertices(i)) whole.push_back(v);
  P.update_world_vertices(0, 3), P.update_world_vertices(3, 10), P.update_world_vertices(10, 11);
  P.update_world_vertices(11, P.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (const Vec2& v : P.world_vertices(i)) {
      ASSERT_EQ(v.x(), whole[k].x()) << "particle " << i;
      ASSERT_EQ(v.y(), whole[k].y()) << "particle " << i;
      ++k;
    }
}
