#include "measure/micromechanics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "geometry/clipping.hpp"
#include "io/checkpoint.hpp"

namespace sprat {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

double eq7_shape(HalfCycle phase, double phi) {
  return phase == HalfCycle::loading ? 1 - std::cos(2 * phi) : 1 - std::sin(2 * phi);
}

Vec2 closest_on_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + s * ab;
}

// The closest points of two convex cores (a point, a segment or a polygon),
// by brute force over vertex–edge pairs: O(n m), fine at sample times.
std::pair<Vec2, Vec2> closest_points(std::span<const Vec2> A, std::span<const Vec2> B) {
  double best = std::numeric_limits<double>::infinity();
  std::pair<Vec2, Vec2> out{A[0], B[0]};
  const auto consider = [&](const Vec2& a, const Vec2& b) {
    const double d = (a - b).squaredNorm();
    if (d < best) best = d, out = {a, b};
  };
  const auto edges = [](std::span<const Vec2> P) { return P.size() < 2 ? 0 : (P.size() == 2 ? 1 : P.size()); };
  for (const Vec2& a : A) {
    if (B.size() == 1) consider(a, B[0]);
    for (std::size_t k = 0; k < edges(B); ++k) consider(a, closest_on_segment(a, B[k], B[(k + 1) % B.size()]));
  }
  for (const Vec2& b : B)
    for (std::size_t k = 0; k < edges(A); ++k) consider(closest_on_segment(b, A[k], A[(k + 1) % A.size()]), b);
  return out;
}

double angle_of(const Vec2& n) {
  double phi = std::atan2(n.y(), n.x());
  if (phi < 0) phi += kTwoPi;
  return phi;
}

ContactRecord record(int i, int j, const ContactState& s) {
  ContactRecord r;
  r.i = i;
  r.j = j;
  r.normal = s.normal;
  r.fn = s.fn;
  r.ft = s.ft;
  r.tan_eta = s.fn > 0 ? std::abs(s.ft) / s.fn : 0.0;
  r.sliding = s.sliding;
  r.points = s.points;
  return r;
}

}  // namespace

std::vector<Vec2> current_vertices(const Particles& p, std::size_t i) {
  const double c = std::cos(p.angle[i]), s = std::sin(p.angle[i]);
  std::vector<Vec2> v;
  v.reserve(p.body_vertices(i).size());
  for (const Vec2& b : p.body_vertices(i)) v.emplace_back(p.position[i] + rotate(b, c, s));
  return v;
}

Vec2 contact_point(const World& world, int i, int j) {
  const Particles& P = world.particles();
  const auto ui = static_cast<std::size_t>(i);
  const std::vector<Vec2> vi = current_vertices(P, ui);
  const double ri = P.sweep_radius(ui);
  if (j < 0) {
    const int w = -1 - j;
    const Vec2 n = Walls::inward_normal(w);
    const double offset = world.walls().offset(w);
    if (ri == 0 && vi.size() >= 3) {
      const Overlap o = intersect_half_plane(vi, n, offset);
      if (o.area > 0) return o.centroid;
    }
    const Vec2 v = *std::min_element(vi.begin(), vi.end(), [&](const Vec2& a, const Vec2& b) { return n.dot(a) < n.dot(b); });
    return v - n * (n.dot(v) - offset);  // onto the wall's face
  }
  const auto uj = static_cast<std::size_t>(j);
  const std::vector<Vec2> vj = current_vertices(P, uj);
  const double rj = P.sweep_radius(uj);
  if (ri == 0 && rj == 0 && vi.size() >= 3 && vj.size() >= 3) {
    const Overlap o = intersect_convex(vi, vj);
    if (o.area > 0) return o.centroid;
    return 0.5 * (P.position[ui] + P.position[uj]);
  }
  const auto [a, b] = closest_points(vi, vj);
  const double d = (b - a).norm();
  if (d == 0) return a;
  return a + (b - a) * (0.5 * (d + ri - rj) / d);  // middle of the lens between the swept boundaries
}

std::vector<ContactRecord> touching_contacts(const World& world, bool with_points) {
  std::vector<ContactRecord> out;
  for (const PairContact& c : world.contacts().pairs())
    if (c.state.touching) out.push_back(record(static_cast<int>(c.i), static_cast<int>(c.j), c.state));
  if (world.has_walls())
    for (std::size_t p = 0; p < world.particles().size(); ++p)
      for (int w = 0; w < kWallCount; ++w) {
        const ContactState& s = world.contacts().wall(p, w);
        if (s.touching) out.push_back(record(static_cast<int>(p), -1 - w, s));
      }
  if (with_points)
    for (ContactRecord& r : out) r.point = contact_point(world, r.i, r.j);
  return out;
}

std::size_t Histogram::total() const {
  std::size_t n = 0;
  for (std::size_t c : counts) n += c;
  return n;
}

Histogram histogram(std::span<const double> values, int bins, double lo, double hi) {
  Histogram h;
  h.lo = lo;
  h.hi = hi > lo ? hi : lo + 1;  // all values equal: one unit-wide range
  h.counts.assign(static_cast<std::size_t>(std::max(1, bins)), 0);
  const double scale = static_cast<double>(h.counts.size()) / (h.hi - h.lo);
  for (double v : values) {
    const double k = std::floor((v - h.lo) * scale);
    const auto last = static_cast<double>(h.counts.size() - 1);
    ++h.counts[static_cast<std::size_t>(std::clamp(k, 0.0, last))];
  }
  return h;
}

ForceDistributions force_distributions(std::span<const ContactRecord> contacts, double mu, int bins) {
  std::vector<double> fn, tan_eta;
  for (const ContactRecord& c : contacts)
    if (!c.is_wall()) {
      fn.push_back(c.fn);
      tan_eta.push_back(c.tan_eta);
    }
  const double fn_max = fn.empty() ? 0.0 : *std::max_element(fn.begin(), fn.end());
  const double eta_max = tan_eta.empty() ? 0.0 : *std::max_element(tan_eta.begin(), tan_eta.end());
  // tan η's range ends at μ (where the peak of Fig. 10 sits) unless round-off
  // or a law-B pair with points on different faces goes beyond it.
  const double eta_hi = std::max(mu, eta_max) * (1 + 1e-12);
  return {histogram(fn, bins, 0.0, fn_max), histogram(tan_eta, bins, 0.0, eta_hi > 0 ? eta_hi : 1.0)};
}

Mat2 fabric_tensor(std::span<const Vec2> normals) {
  Mat2 F = Mat2::Zero();
  for (const Vec2& n : normals) F += n * n.transpose() / n.squaredNorm();
  return normals.empty() ? F : Mat2(F / static_cast<double>(normals.size()));
}

double OrientationHistogram::bin_width() const { return kTwoPi / static_cast<double>(counts.size()); }
double OrientationHistogram::bin_centre(std::size_t k) const { return (static_cast<double>(k) + 0.5) * bin_width(); }

OrientationHistogram orientation_histogram(std::span<const Vec2> normals, int bins, std::size_t particles) {
  OrientationHistogram h;
  h.counts.assign(static_cast<std::size_t>(std::max(1, bins)), 0);
  const auto n_bins = static_cast<double>(h.counts.size());
  const auto bin = [&](double phi) {
    const auto k = static_cast<std::size_t>(std::floor(phi / kTwoPi * n_bins));
    return std::min(k, h.counts.size() - 1);
  };
  for (const Vec2& n : normals) {
    const double phi = angle_of(n);
    ++h.counts[bin(phi)];
    ++h.counts[bin(std::fmod(phi + std::numbers::pi, kTwoPi))];
  }
  h.omega.resize(h.counts.size());
  const double norm = particles ? 1.0 / (static_cast<double>(particles) * h.bin_width()) : 0.0;
  for (std::size_t k = 0; k < h.counts.size(); ++k) h.omega[k] = static_cast<double>(h.counts[k]) * norm;
  return h;
}

// Both fits are linear least squares on the bin centres φ_k: the one-term
// eq. 7 in closed form, the three-term Fourier fit by its normal equations.
Eq7Fit fit_eq7(const OrientationHistogram& h, HalfCycle phase, double coordination, double axis) {
  Eq7Fit f;
  double og = 0, gg = 0, mean = 0;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < h.omega.size(); ++k) {
    const double phi = h.bin_centre(k);
    const double g = eq7_shape(phase, phi - axis);
    og += h.omega[k] * g;
    gg += g * g;
    mean += h.omega[k];
    const Eigen::Vector3d row(1.0, std::cos(2 * phi), std::sin(2 * phi));
    A += row * row.transpose();
    b += row * h.omega[k];
  }
  if (h.omega.empty()) return f;
  mean /= static_cast<double>(h.omega.size());
  f.coefficient = gg > 0 ? og / gg : 0.0;
  f.n_s = coordination > 0 ? kTwoPi * f.coefficient / coordination : 0.0;
  double ss_res = 0, ss_tot = 0;
  for (std::size_t k = 0; k < h.omega.size(); ++k) {
    const double phi = h.bin_centre(k);
    const double g = eq7_shape(phase, phi - axis);
    ss_res += std::pow(h.omega[k] - f.coefficient * g, 2);
    ss_tot += std::pow(h.omega[k] - mean, 2);
  }
  f.r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : 0.0;
  if (h.omega.size() >= 3) {
    const Eigen::Vector3d c = A.ldlt().solve(b);
    f.c0 = c[0], f.c_cos = c[1], f.c_sin = c[2];
  }
  return f;
}

// Per particle: F = (Σ ΔU ΔXᵀ)(Σ ΔX ΔXᵀ)⁻¹ over its neighbours k, with
// ΔX = X_k − X_i and ΔU = u_k − u_i; ω = (F_xy − F_yx)/2. The fit is refused
// when Σ ΔX ΔXᵀ is near singular (neighbours on one line).
ParticleVorticity particle_vorticity(std::span<const Vec2> reference, std::span<const Vec2> displacement,
                                     std::span<const std::pair<int, int>> pairs) {
  const std::size_t n = reference.size();
  std::vector<Mat2> A(n, Mat2::Zero()), B(n, Mat2::Zero());
  ParticleVorticity out;
  out.omega.assign(n, 0.0);
  out.neighbours.assign(n, 0);
  out.fitted.assign(n, false);
  const auto add = [&](std::size_t a, std::size_t b) {
    const Vec2 dX = reference[b] - reference[a];
    const Vec2 dU = displacement[b] - displacement[a];
    A[a] += dU * dX.transpose();
    B[a] += dX * dX.transpose();
    ++out.neighbours[a];
  };
  for (const auto& [i, j] : pairs) {
    if (i < 0 || j < 0) continue;
    add(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
    add(static_cast<std::size_t>(j), static_cast<std::size_t>(i));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double tr = B[i].trace();
    if (out.neighbours[i] < 2 || !(B[i].determinant() > 1e-6 * tr * tr)) continue;
    const Mat2 F = A[i] * B[i].inverse();
    out.omega[i] = 0.5 * (F(0, 1) - F(1, 0));
    out.fitted[i] = true;
  }
  return out;
}

void SlipTracker::update(const World& world, std::span<const ContactRecord> contacts) {
  const Particles& P = world.particles();
  const bool first = position_.empty();
  for (auto& [key, s] : pairs_) s.touching = false;
  for (const ContactRecord& c : contacts) {
    if (c.is_wall()) continue;
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    const Vec2 t = perp(c.normal);
    const double elastic = k_t_ > 0 ? -c.ft / (k_t_ * std::max(1, c.points)) : 0.0;
    auto [it, fresh] = pairs_.try_emplace({c.i, c.j});
    PairSlip& s = it->second;
    const bool continuing = !fresh && !first && s.elastic_valid;
    if (continuing) {
      const Vec2 du_j = (P.position[j] - position_[j]) + cross(P.angle[j] - angle_[j], c.point - P.position[j]);
      const Vec2 du_i = (P.position[i] - position_[i]) + cross(P.angle[i] - angle_[i], c.point - P.position[i]);
      s.xi += (du_j - du_i).dot(t) - (elastic - s.elastic);
    }
    s.elastic = elastic;
    s.elastic_valid = true;
    s.touching = true;
  }
  // A pair that let go restarts its elastic reference when it touches again.
  for (auto& [key, s] : pairs_)
    if (!s.touching) s.elastic_valid = false;
  position_.assign(P.position.begin(), P.position.end());
  angle_.assign(P.angle.begin(), P.angle.end());
}

double SlipTracker::slip(int i, int j) const {
  const auto it = pairs_.find({i, j});
  return it == pairs_.end() ? 0.0 : it->second.xi / length_;
}

namespace {
// One pair of SlipTracker in a checkpoint: no padding bytes.
struct SavedSlip {
  std::int32_t i, j;
  double xi, elastic;
  std::int32_t elastic_valid, touching;
};
}  // namespace

void SlipTracker::save(CheckpointWriter& out) const {
  std::vector<SavedSlip> v;
  v.reserve(pairs_.size());
  for (const auto& [key, s] : pairs_) v.push_back({key.first, key.second, s.xi, s.elastic, s.elastic_valid, s.touching});
  out.put(v);
  out.put(position_);
  out.put(angle_);
}

void SlipTracker::restore(CheckpointReader& in) {
  std::vector<SavedSlip> v;
  in.get(v);
  pairs_.clear();
  for (const SavedSlip& s : v) pairs_[{s.i, s.j}] = {s.xi, s.elastic, s.elastic_valid != 0, s.touching != 0};
  in.get(position_);
  in.get(angle_);
}

std::vector<std::pair<int, int>> most_frequent(const std::map<std::pair<int, int>, int>& counts, int k) {
  std::vector<std::pair<std::pair<int, int>, int>> v(counts.begin(), counts.end());
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::vector<std::pair<int, int>> out;
  for (std::size_t n = 0; n < v.size() && static_cast<int>(n) < k; ++n) out.push_back(v[n].first);
  return out;
}

}  // namespace sprat
