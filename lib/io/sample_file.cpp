#include "io/sample_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "io/csv.hpp"

namespace sprat {

Scene snapshot_scene(const Scene& base, const World& world) {
  Scene s = base;
  s.sample.reset();
  s.particles.clear();
  s.contacts.clear();
  const Particles& P = world.particles();
  for (std::size_t i = 0; i < P.size(); ++i) {
    ParticleSpec spec;
    const double c = std::cos(P.angle[i]), sn = std::sin(P.angle[i]);
    for (const Vec2& v : P.body_vertices(i)) spec.vertices.emplace_back(P.position[i] + rotate(v, c, sn));
    spec.radius = P.sweep_radius(i);  // spheropolygons (law B) keep their sweep
    spec.velocity = P.velocity[i];
    spec.angular_velocity = P.angular_velocity[i];
    s.particles.push_back(std::move(spec));
  }
  if (world.has_walls()) {
    const Walls& W = world.walls();
    s.walls.position = W.position;
  }
  auto keep = [&s](int i, int j, const ContactState& st) {
    for (int k = 0; k < st.springs; ++k) {
      const Spring& sp = st.spring[k];
      s.contacts.push_back({i, j, static_cast<int>(sp.feature), sp.xi, sp.anchor_i, sp.anchor_j});
    }
  };
  for (const PairContact& c : world.contacts().pairs()) keep(static_cast<int>(c.i), static_cast<int>(c.j), c.state);
  if (world.has_walls())
    for (std::size_t i = 0; i < P.size(); ++i)
      for (int w = 0; w < kWallCount; ++w) keep(static_cast<int>(i), -1 - w, world.contacts().wall(i, w));
  return s;
}

void write_text_file(const std::string& path, const std::string& text) {
  // Written beside the target and renamed, so a crash never leaves a half file.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw IoError(path + ": cannot write: " + std::strerror(errno));
    f << text;
    f.flush();
    if (!f) {
      const std::string reason = std::strerror(errno);
      f.close();
      std::remove(tmp.c_str());  // no half-written file is left behind
      throw IoError(path + ": write failed: " + reason);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw IoError(path + ": cannot rename: " + std::strerror(errno));
}

Scene with_sample(const Scene& scene, const Scene& sample) {
  Scene s = scene;
  s.sample.reset();
  s.particles = sample.particles;
  s.contacts = sample.contacts;
  s.walls.position = sample.walls.position;
  return s;
}

}  // namespace sprat
