// libFuzzer target: a scene file from arbitrary bytes, turned into a world
// (World::from_scene: particle validation, walls, springs, time step) and
// stepped a few times. Built only with SPRAT_FUZZ=ON (scripts/fuzz). The
// contract checked: a SceneError, an InstabilityError (a Δt too large for the
// scene), or a world that steps — never another exception, a crash, a hang
// or undefined behaviour (ASan + UBSan).
// Generated samples are limited to 5 × 5 cells: a big [sample] is slow by
// request, not by a bug.
#include <cstdint>
#include <string>

#include "fuzz_input.hpp"
#include "io/scene.hpp"
#include "world/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sprat::Scene scene;
  try {
    scene = sprat::parse_scene(text, "fuzz.toml");
  } catch (const sprat::SceneError&) {
    return 0;
  }
  if (scene.particles.empty() && scene.sample &&
      static_cast<std::int64_t>(scene.sample->cells_x) * scene.sample->cells_y > 25)
    return 0;
  if (scene.particles.size() > 64) return 0;
  try {
    sprat::World world = sprat::World::from_scene(scene);
    world.initialise();
    for (int k = 0; k < 8; ++k) world.step();
  } catch (const sprat::SceneError&) {
  } catch (const sprat::InstabilityError&) {  // a run stopped as unstable (Δt too large): documented
  }
  return 0;
}
