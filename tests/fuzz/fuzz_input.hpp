#pragma once
// Turns libFuzzer's bytes into the inputs of the geometry kernels: doubles
// that are often special (NaN, ±inf, ±0, denormals, huge, tiny), small grid
// numbers (so that valid and degenerate polygons — shared edges, collinear
// vertices — come up often), and convex polygons of any size and position.
// Reading past the end gives zeros, so every byte string is an input.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include "geometry/vec.hpp"

namespace sprat::fuzz {

// A violated contract: print what and abort, which libFuzzer reports as a
// crash and saves the input.
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "contract violated: %s\n", what);
  std::abort();
}
inline void check(bool ok, const char* what) {
  if (!ok) fail(what);
}
inline bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

// With SPRAT_FUZZ_VERBOSE set (e.g. when replaying a crash), the decoded
// inputs are printed as exact hexadecimal floats, ready to paste into a test.
inline bool verbose() {
  static const bool on = std::getenv("SPRAT_FUZZ_VERBOSE") != nullptr;
  return on;
}
inline void dump(const char* what, double x) {
  if (verbose()) std::fprintf(stderr, "%s: %a\n", what, x);
}
inline void dump(const char* what, const std::vector<Vec2>& v) {
  if (!verbose()) return;
  std::fprintf(stderr, "%s (%zu):", what, v.size());
  for (const Vec2& p : v) std::fprintf(stderr, " {%a, %a},", p.x(), p.y());
  std::fprintf(stderr, "\n");
}

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

  double raw_double() {
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits |= static_cast<std::uint64_t>(byte()) << (8 * k);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }

  // Any double, special values and grid numbers favoured.
  double number() {
    const std::uint8_t tag = byte();
    if (tag < 48) return raw_double();
    if (tag < 112) return special(tag - 48);
    // A grid number: a small integer times a power of two (exact sums and
    // products, so exact collinearity and coincidence happen).
    const auto mantissa = static_cast<std::int8_t>(byte());
    const int exponent = static_cast<int>(tag % 16) - 8;
    return std::ldexp(static_cast<double>(mantissa), exponent);
  }

  // A "scale" for a generated shape: a power of ten from 1e-320 to 1e300, or any double.
  double scale() {
    const std::uint8_t tag = byte();
    if (tag < 32) return number();
    return std::pow(10.0, static_cast<int>(tag % 63) * 10 - 320);
  }

  // A sweep radius or a length: often moderate, sometimes anything.
  double length() {
    const std::uint8_t tag = byte();
    if (tag < 64) return number();
    return std::ldexp(1.0 + byte() / 256.0, static_cast<int>(tag % 64) - 40);
  }

  Vec2 vec2() {
    const double x = number();
    return {x, number()};
  }

  // Vertices given one by one (arbitrary, usually not convex).
  std::vector<Vec2> raw_polygon(std::size_t max_vertices) {
    const std::size_t n = byte() % (max_vertices + 1);
    std::vector<Vec2> v;
    v.reserve(n);
    for (std::size_t k = 0; k < n; ++k) v.push_back(vec2());
    return v;
  }

  // A convex CCW polygon in exact arithmetic: n points on an ellipse with
  // semi-axes scale·(sx, sy), at increasing angles, about `centre`. Rounding
  // and huge or tiny scales may still make it invalid; from_world decides.
  std::vector<Vec2> convex_polygon(std::size_t min_vertices, std::size_t max_vertices) {
    const std::size_t n = min_vertices + byte() % (max_vertices - min_vertices + 1);
    const Vec2 centre = byte() < 128 ? Vec2(Vec2::Zero()) : vec2();
    const double s = scale();
    const double sx = s * (1.0 + byte() / 64.0), sy = s * (1.0 + byte() / 64.0);
    const double phase = byte() * (2 * std::numbers::pi / 256);
    std::vector<double> steps(n);
    double total = 0;
    for (double& w : steps) total += (w = 1.0 + byte());
    std::vector<Vec2> v;
    v.reserve(n);
    double a = phase;
    for (std::size_t k = 0; k < n; ++k) {
      v.push_back(centre + Vec2(sx * std::cos(a), sy * std::sin(a)));
      a += 2 * std::numbers::pi * steps[k] / total;
    }
    return v;
  }

 private:
  static double special(int k) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    constexpr double big = std::numeric_limits<double>::max();
    constexpr double small = std::numeric_limits<double>::min();
    constexpr double denorm = std::numeric_limits<double>::denorm_min();
    constexpr double eps = std::numeric_limits<double>::epsilon();
    static constexpr std::array kValues{
        0.0,   -0.0,  nan,     -nan,    inf,     -inf,   big,     -big,     small,   -small,  denorm, -denorm,
        eps,   -eps,  1.0,     -1.0,    0.5,     2.0,    1e-300,  1e300,    1e-160,  1e160,  1e-154, 1e154,
        1e-14, 1e-12, 1e-6,    1e6,     0.01,    -0.01,  0.1,     3.0,      1e-308,  4e-320, 1e150,  -1e150,
        1e308, 1e-15, 1 + eps, 1 - eps, 0x1p-26, 0x1p26, 1e-320,  0x1p-537, 0x1p512, 1e-3,   1e3,    1e-9,
    };
    return kValues[static_cast<std::size_t>(k) % kValues.size()];
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace sprat::fuzz
