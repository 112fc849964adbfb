// World checkpoints: what a run needs beyond its scene to continue bit for
// bit (see World::prepare_checkpoint in world.hpp).
#include "io/checkpoint.hpp"
#include "world/world.hpp"

namespace sprat {

// Between steps the state is complete except for what depends on history:
// the Verlet list's reference positions (when it rebuilds next) and the
// CVODE solver's internal history. Both are reset here, in the run that
// writes a checkpoint and in the run that resumes, so neither differs.
void World::prepare_checkpoint() {
  if (!initialised_) initialise();
  rebuild_neighbours();
  adaptive_.valid = false;
  if (events_.enabled) {  // the event reference from the state itself, as a resumed run has it
    particles_.update_world_vertices();
    contact_structure(events_.reference);
  }
}

void World::save(CheckpointWriter& out) const {
  out.section("WRLD");
  out.put(time_), out.put(steps_), out.put(initialised_);
  out.put(gravity_), out.put(held_wall_position_), out.put(ledger_);
  particles_.save(out);
  out.put(has_walls());
  if (walls_) walls_->save(out);
  integrator_.save(out);
  out.put(translation_acceleration_), out.put(rotation_acceleration_);
  contacts_.save(out);
  if (events_.enabled) {
    out.section("EVNT");
    out.put(events_.bridging);
  }
}

void World::restore(CheckpointReader& in) {
  in.section("WRLD");
  in.get(time_), in.get(steps_), in.get(initialised_);
  in.get(gravity_), in.get(held_wall_position_), in.get(ledger_);
  particles_.restore(in);
  if (in.get<bool>() != has_walls()) in.fail("walls present in one of the checkpoint and the run's scene only");
  if (walls_) walls_->restore(in);
  integrator_.restore(in);
  in.get_exact(std::span(translation_acceleration_), "translational accelerations");
  in.get_exact(std::span(rotation_acceleration_), "angular accelerations");
  contacts_.restore(in, particles_.size());
  forget_wall_activity();
  if (events_.enabled) {
    in.section("EVNT");
    in.get(events_.bridging);
  }
  rebuild_neighbours();
  adaptive_.valid = false;
  if (events_.enabled) {
    particles_.update_world_vertices();
    contact_structure(events_.reference);
  }
}

}  // namespace sprat
