#include "io/micro_output.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include <fmt/format.h>

#include "io/checkpoint.hpp"

namespace sprat {

namespace fs = std::filesystem;

namespace {

constexpr int kForceBins = 100;       // Fig. 10
constexpr int kOrientationBins = 36;  // 10° bins for Ω^s(φ), Fig. 11
// Cycle-1 trajectories are buffered for every pair until the tracked ones are
// chosen at the end of cycle 1; beyond this many rows (64 B each) the buffer
// stops and the tracked trajectories start later (README says so).
constexpr std::size_t kMaxBufferedRows = 1'000'000;

const char* phase_name(int half) { return half % 2 == 0 ? "loading" : "unloading"; }

std::vector<std::pair<int, int>> particle_pairs(const std::vector<ContactRecord>& contacts) {
  std::vector<std::pair<int, int>> out;
  for (const ContactRecord& c : contacts)
    if (!c.is_wall()) out.emplace_back(c.i, c.j);
  return out;
}

std::string numbered(const char* stem, int cycle, const char* ext) { return fmt::format("{}_{:06d}.{}", stem, cycle, ext); }

// The files that grow through the run (in micro/), and their columns.
constexpr const char* kDistributions = "distributions.csv";
constexpr const char* kFabric = "fabric.csv";
constexpr const char* kOrientation = "sliding_orientation.csv";
constexpr const char* kTracks = "tracked_contacts.csv";
constexpr const char* kDistributionColumns[] = {"kind", "cycle", "bin_lo", "bin_hi", "count"};
constexpr const char* kFabricColumns[] = {"phase", "cycle", "t_end", "contacts", "F_xx", "F_xy", "F_yy", "sliding",
                                          "Fs_xx", "Fs_xy", "Fs_yy", "coordination", "slid_fraction",
                                          "eq7_coefficient", "eq7_n_s", "eq7_r2", "eq7_vertical_coefficient",
                                          "eq7_vertical_n_s", "eq7_vertical_r2", "fourier_c0", "fourier_cos2",
                                          "fourier_sin2"};
constexpr const char* kOrientationColumns[] = {"phase", "cycle", "phi_lo", "phi_hi", "count", "omega"};
constexpr const char* kTrackColumns[] = {"t", "cycle", "i", "j", "touching", "fn", "ft", "tan_eta", "sliding", "xi"};

}  // namespace

MicroOutput::MicroOutput(const World& world, const Scene& scene, const fs::path& dir, Mode mode)
    : world_(world),
      micro_dir_(dir / "micro"),
      vtk_dir_(dir / "vtk"),
      micro_(scene.output.micro),
      vtk_(scene.output.vtk),
      every_(scene.output.micro_every),
      tracked_count_(scene.output.micro_tracked),
      mu_(scene.contact.mu),
      period_(scene.loading.period),
      start_step_(world.steps()),
      steps_per_cycle_(std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(2 * scene.loading.period / world.dt())))),
      slip_(scene.contact.tangential == "none" ? 0.0 : scene.contact.k_t, length_scale(scene, world.particles())) {
  if (mode == Mode::resume) return;
  const Particles& P = world.particles();
  start_position_.assign(P.position.begin(), P.position.end());
  start_angle_.assign(P.angle.begin(), P.angle.end());
  cycle_position_ = start_position_;
  cycle_angle_ = start_angle_;
  if (micro_) {
    create_folder(micro_dir_.string());
    distributions_.emplace(micro_file(kDistributions), kDistributionColumns);
    fabric_.emplace(micro_file(kFabric), kFabricColumns);
    orientation_.emplace(micro_file(kOrientation), kOrientationColumns);
    tracks_.emplace(micro_file(kTracks), kTrackColumns);
  }
  if (vtk_) {
    create_folder(vtk_dir_.string());
    particles_pvd_.emplace((vtk_dir_ / "particles.pvd").string());
    contacts_pvd_.emplace((vtk_dir_ / "contacts.pvd").string());
  }
  // A world loaded from a prepared sample has not evaluated its contacts yet
  // (run_cycles' first step does): snapshot 0 then comes from a copy built
  // from the same scene, its forces evaluated once. The run itself is not
  // touched, so its results do not depend on this output.
  if (world.steps() == 0) {
    World probe = World::from_scene(scene);
    probe.initialise();
    snapshot(probe, 0, 0.0);
    if (micro_) slip_.update(probe, touching_contacts(probe));
  } else {
    snapshot(world, 0, 0.0);
    if (micro_) slip_.update(world, touching_contacts(world));
  }
  if (distributions_) distributions_->flush();
}

// From the step count, as run_cycles counts its cycles (a cycle is
// round(2 t0 / Δt) steps), so the halves never drift from the cycles.
int MicroOutput::half_cycle_of() const {
  const std::uint64_t k = world_.steps() - start_step_;
  if (k == 0) return 0;
  const std::uint64_t cycle = (k - 1) / steps_per_cycle_;  // 0-based
  const std::uint64_t in_cycle = k - cycle * steps_per_cycle_;  // 1 … steps_per_cycle
  return static_cast<int>(2 * cycle + (2 * in_cycle > steps_per_cycle_ ? 1 : 0));
}

void MicroOutput::sample(const Measurement& m) {
  if (micro_) observe(m.time);
}

// One sample: half-cycle bookkeeping, sliding set, slip, tracked rows.
void MicroOutput::observe(double time) {
  if (world_.steps() == last_observed_step_) return;  // cycle_done right after a sample at the same step
  last_observed_step_ = world_.steps();
  const int half = half_cycle_of();
  if (half != half_) {
    close_half_cycle();
    half_ = half;
  }
  half_seen_ = true;
  const std::vector<ContactRecord> contacts = touching_contacts(world_);
  slip_.update(world_, contacts);
  last_normals_.clear();
  for (const ContactRecord& c : contacts) {
    if (c.is_wall()) continue;
    last_normals_.push_back(c.normal);
    if (c.sliding) sliding_in_half_.try_emplace({c.i, c.j}, c.normal);
  }
  const std::size_t n = world_.particles().size();
  last_coordination_ = n ? 2.0 * static_cast<double>(last_normals_.size()) / static_cast<double>(n) : 0.0;

  const int cycle = half / 2 + 1;
  if (!tracked_chosen_) {
    for (const ContactRecord& c : contacts) {
      if (c.is_wall()) continue;
      if (c.sliding) ++first_cycle_sliding_[{c.i, c.j}];
      if (first_cycle_rows_.size() < kMaxBufferedRows)
        first_cycle_rows_.push_back({time, cycle, c.i, c.j, true, c.fn, c.ft, c.tan_eta, c.sliding, slip_.slip(c.i, c.j)});
    }
    return;
  }
  for (const auto& pair : tracked_) {
    const int i = pair.first, j = pair.second;  // named: clang 14 cannot capture structured bindings in a lambda yet (C++20)
    const auto it = std::find_if(contacts.begin(), contacts.end(), [&](const ContactRecord& c) { return c.i == i && c.j == j; });
    if (it != contacts.end())
      write_track_row({time, cycle, i, j, true, it->fn, it->ft, it->tan_eta, it->sliding, slip_.slip(i, j)});
    else
      write_track_row({time, cycle, i, j, false, 0, 0, 0, false, slip_.slip(i, j)});
  }
}

std::array<double, 10> MicroOutput::track_columns(const TrackRow& r) {
  return {r.t, double(r.cycle), double(r.i), double(r.j), r.touching ? 1.0 : 0.0, r.fn, r.ft, r.tan_eta,
          r.sliding ? 1.0 : 0.0, r.xi};
}

MicroOutput::TrackRow MicroOutput::track_row(const std::array<double, 10>& c) {
  return {c[0], int(c[1]), int(c[2]), int(c[3]), c[4] != 0, c[5], c[6], c[7], c[8] != 0, c[9]};
}

void MicroOutput::write_track_row(const TrackRow& r) { tracks_->row(track_columns(r)); }

// The half-cycle's rows: fabric of the touching contacts at its last sample
// and of the contacts that slid at any of its samples, Ω^s and its eq. 7 fit.
void MicroOutput::close_half_cycle() {
  if (!half_seen_ || !micro_) return;
  std::vector<Vec2> sliding;
  for (const auto& [pair, n] : sliding_in_half_) sliding.push_back(n);
  const Mat2 F = fabric_tensor(last_normals_), Fs = fabric_tensor(sliding);
  const OrientationHistogram h = orientation_histogram(sliding, kOrientationBins, world_.particles().size());
  const HalfCycle phase = half_ % 2 == 0 ? HalfCycle::loading : HalfCycle::unloading;
  const Eq7Fit fit = fit_eq7(h, phase, last_coordination_);  // φ from +x, as the histogram
  const Eq7Fit vertical = fit_eq7(h, phase, last_coordination_, std::numbers::pi / 2);  // φ from the load axis
  const int cycle = half_ / 2 + 1;
  const double slid_fraction = last_normals_.empty() ? 0.0 : static_cast<double>(sliding.size()) / static_cast<double>(last_normals_.size());
  fabric_->row(phase_name(half_), {double(cycle), (half_ + 1) * period_, double(last_normals_.size()), F(0, 0), F(0, 1),
                                   F(1, 1), double(sliding.size()), Fs(0, 0), Fs(0, 1), Fs(1, 1), last_coordination_, slid_fraction,
                                   fit.coefficient, fit.n_s, fit.r2, vertical.coefficient, vertical.n_s, vertical.r2,
                                   fit.c0, fit.c_cos, fit.c_sin});
  for (std::size_t k = 0; k < h.counts.size(); ++k)
    orientation_->row(phase_name(half_), {double(cycle), double(k) * h.bin_width(), double(k + 1) * h.bin_width(),
                                          double(h.counts[k]), h.omega[k]});
  sliding_in_half_.clear();
  half_seen_ = false;
}

void MicroOutput::cycle_done(const CycleRow& r, double, std::uint64_t) {
  const double time = r.state.time;
  if (micro_) {
    observe(time);
    close_half_cycle();
    half_ = 2 * r.cycle;
    if (!tracked_chosen_) {
      tracked_ = most_frequent(first_cycle_sliding_, tracked_count_);
      tracked_chosen_ = true;
      for (const TrackRow& row : first_cycle_rows_)
        if (std::find(tracked_.begin(), tracked_.end(), std::pair{row.i, row.j}) != tracked_.end()) write_track_row(row);
      first_cycle_rows_ = {};
      first_cycle_sliding_.clear();
    }
  }
  if (r.cycle % every_ == 0) snapshot(world_, r.cycle, time);
  const Particles& P = world_.particles();
  cycle_position_.assign(P.position.begin(), P.position.end());
  cycle_angle_.assign(P.angle.begin(), P.angle.end());
  if (micro_) {
    distributions_->flush();
    fabric_->flush();
    orientation_->flush();
    tracks_->flush();
  }
}

// A cycle-1 row in a checkpoint: its columns, as written to the CSV.
using SavedTrackRow = std::array<double, 10>;

// A map keyed by particle pairs in a checkpoint: its keys, then its values.
template <class V>
void put_map(CheckpointWriter& out, const std::map<std::pair<int, int>, V>& m) {
  std::vector<std::pair<int, int>> keys;
  std::vector<V> values;
  for (const auto& [key, value] : m) {
    keys.push_back(key);
    values.push_back(value);
  }
  out.put(keys);
  out.put(values);
}

template <class V>
void get_map(CheckpointReader& in, std::map<std::pair<int, int>, V>& m) {
  std::vector<std::pair<int, int>> keys;
  std::vector<V> values;
  in.get(keys);
  in.get(values);
  if (keys.size() != values.size()) in.fail("micromechanics: a map's keys and values differ in number");
  m.clear();
  for (std::size_t k = 0; k < keys.size(); ++k) m.emplace(keys[k], values[k]);
}

void MicroOutput::save(CheckpointWriter& out) {
  out.section("MICR");
  out.put<std::int32_t>(micro_);
  out.put<std::int32_t>(vtk_);
  out.put(start_step_);
  out.put(last_observed_step_);
  out.put(start_position_);
  out.put(cycle_position_);
  out.put(start_angle_);
  out.put(cycle_angle_);
  out.put<std::int32_t>(half_);
  out.put<std::int32_t>(half_seen_);
  put_map(out, sliding_in_half_);
  out.put(last_normals_);
  out.put(last_coordination_);
  slip_.save(out);
  put_map(out, first_cycle_sliding_);
  std::vector<SavedTrackRow> rows;
  rows.reserve(first_cycle_rows_.size());
  for (const TrackRow& r : first_cycle_rows_) rows.push_back(track_columns(r));
  out.put(rows);
  out.put(tracked_);
  out.put<std::int32_t>(tracked_chosen_);
  out.section("MCSV");
  for (std::optional<CsvFile>* f : {&distributions_, &fabric_, &orientation_, &tracks_}) {
    if (!*f) continue;
    (*f)->sync();
    out.put((*f)->bytes());
  }
  for (const std::optional<PvdCollection>* p : {&particles_pvd_, &contacts_pvd_})
    if (*p) (*p)->save(out);
}

void MicroOutput::restore(CheckpointReader& in) {
  const char* keys_changed = "; the scene's [output] micro / vtk must be as when the run started";
  if (in.at_end()) in.fail(std::string("holds no micromechanics state (the run started without micro or vtk)") + keys_changed);
  in.section("MICR");
  const bool micro = in.get<std::int32_t>() != 0, vtk = in.get<std::int32_t>() != 0;
  if (micro != micro_ || vtk != vtk_)
    in.fail(fmt::format("was written with micro = {}, vtk = {}{}", micro, vtk, keys_changed));
  in.get(start_step_);
  in.get(last_observed_step_);
  in.get(start_position_);
  in.get(cycle_position_);
  in.get(start_angle_);
  in.get(cycle_angle_);
  half_ = in.get<std::int32_t>();
  half_seen_ = in.get<std::int32_t>() != 0;
  get_map(in, sliding_in_half_);
  in.get(last_normals_);
  in.get(last_coordination_);
  slip_.restore(in);
  get_map(in, first_cycle_sliding_);
  std::vector<SavedTrackRow> rows;
  in.get(rows);
  first_cycle_rows_.clear();
  for (const SavedTrackRow& c : rows) first_cycle_rows_.push_back(track_row(c));
  in.get(tracked_);
  tracked_chosen_ = in.get<std::int32_t>() != 0;
  if (start_position_.size() != world_.particles().size())
    in.fail(fmt::format("micromechanics: {} reference positions for {} particles", start_position_.size(),
                        world_.particles().size()));
  in.section("MCSV");
  if (micro_) {
    const auto bytes = [&] { return in.get<std::uint64_t>(); };
    const std::uint64_t d = bytes(), f = bytes(), o = bytes(), t = bytes();
    distributions_ = CsvFile::resume(micro_file(kDistributions), kDistributionColumns, d);
    fabric_ = CsvFile::resume(micro_file(kFabric), kFabricColumns, f);
    orientation_ = CsvFile::resume(micro_file(kOrientation), kOrientationColumns, o);
    tracks_ = CsvFile::resume(micro_file(kTracks), kTrackColumns, t);
  }
  if (vtk_) {
    particles_pvd_.emplace((vtk_dir_ / "particles.pvd").string());
    contacts_pvd_.emplace((vtk_dir_ / "contacts.pvd").string());
    particles_pvd_->restore(in);
    contacts_pvd_->restore(in);
  }
}

void MicroOutput::snapshot(const World& world, int cycle, double time) {
  const std::vector<ContactRecord> contacts = touching_contacts(world);
  if (micro_) {
    write_contacts(contacts, cycle);
    const ForceDistributions d = force_distributions(contacts, mu_, kForceBins);
    for (const auto& [kind, h] : {std::pair{"fn", &d.fn}, std::pair{"tan_eta", &d.tan_eta}})
      for (std::size_t k = 0; k < h->counts.size(); ++k)
        distributions_->row(kind, {double(cycle), h->lo + double(k) * h->bin_width(),
                                   h->lo + double(k + 1) * h->bin_width(), double(h->counts[k])});
    write_particles(world, contacts, cycle);
  }
  if (vtk_) write_vtk(world, contacts, cycle, time);
}

void MicroOutput::write_contacts(const std::vector<ContactRecord>& contacts, int cycle) {
  CsvFile f((micro_dir_ / fmt::format("cycle_{}_contacts.csv", cycle)).string(),
            {"i", "j", "nx", "ny", "fn", "ft", "tan_eta", "sliding", "points", "x", "y"});
  for (const ContactRecord& c : contacts)
    f.row({double(c.i), double(c.j), c.normal.x(), c.normal.y(), c.fn, c.ft, c.tan_eta, c.sliding ? 1.0 : 0.0,
           double(c.points), c.point.x(), c.point.y()});
  f.flush();
}

void MicroOutput::write_particles(const World& world, const std::vector<ContactRecord>& contacts, int cycle) {
  const Particles& P = world.particles();
  std::vector<Vec2> u(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) u[i] = P.position[i] - cycle_position_[i];
  const ParticleVorticity w = particle_vorticity(cycle_position_, u, particle_pairs(contacts));
  CsvFile f((micro_dir_ / fmt::format("particles_cycle_{}.csv", cycle)).string(),
            {"i", "x", "y", "ux", "uy", "rotation", "ux_total", "uy_total", "rotation_total", "vx", "vy",
             "angular_velocity", "vorticity", "vorticity_neighbours", "vorticity_fitted"});
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vec2 total = P.position[i] - start_position_[i];
    f.row({double(i), P.position[i].x(), P.position[i].y(), u[i].x(), u[i].y(), P.angle[i] - cycle_angle_[i],
           total.x(), total.y(), P.angle[i] - start_angle_[i], P.velocity[i].x(), P.velocity[i].y(),
           P.angular_velocity[i], w.omega[i], double(w.neighbours[i]), w.fitted[i] ? 1.0 : 0.0});
  }
  f.flush();
}

// Particles: polygons (law B: the cores, without the rounded rim) with their
// kinematics; contacts: lines between the centres of touching particle
// pairs (wall contacts are in the CSV only).
void MicroOutput::write_vtk(const World& world, const std::vector<ContactRecord>& contacts, int cycle, double time) {
  const Particles& P = world.particles();
  const std::size_t n = P.size();
  std::vector<std::vector<Vec2>> polygons(n);
  std::vector<Vec2> u(n);
  VtkCellField id{"id", 1, {}, true}, velocity{"velocity", 3, {}}, spin{"angular_velocity", 1, {}},
      rotation{"rotation", 1, {}}, displacement{"displacement", 3, {}}, displacement_cycle{"displacement_cycle", 3, {}},
      rotation_cycle{"rotation_cycle", 1, {}}, vorticity{"vorticity", 1, {}}, radius{"sweep_radius", 1, {}};
  for (std::size_t i = 0; i < n; ++i) u[i] = P.position[i] - cycle_position_[i];
  const ParticleVorticity w = particle_vorticity(cycle_position_, u, particle_pairs(contacts));
  for (std::size_t i = 0; i < n; ++i) {
    polygons[i] = current_vertices(P, i);
    const Vec2 total = P.position[i] - start_position_[i];
    id.values.push_back(double(i));
    velocity.values.insert(velocity.values.end(), {P.velocity[i].x(), P.velocity[i].y(), 0.0});
    spin.values.push_back(P.angular_velocity[i]);
    rotation.values.push_back(P.angle[i] - start_angle_[i]);
    displacement.values.insert(displacement.values.end(), {total.x(), total.y(), 0.0});
    displacement_cycle.values.insert(displacement_cycle.values.end(), {u[i].x(), u[i].y(), 0.0});
    rotation_cycle.values.push_back(P.angle[i] - cycle_angle_[i]);
    vorticity.values.push_back(w.omega[i]);
    radius.values.push_back(P.sweep_radius(i));
  }
  const std::string particles_file = numbered("particles", cycle, "vtp");
  const std::vector<VtkCellField> particle_fields{id, velocity, spin, rotation, displacement, displacement_cycle,
                                                  rotation_cycle, vorticity, radius};
  write_polygons_vtp((vtk_dir_ / particles_file).string(), polygons, particle_fields);
  particles_pvd_->add(time, particles_file);

  std::vector<std::pair<int, int>> lines;
  VtkCellField fn{"fn", 1, {}}, ft{"ft", 1, {}}, tan_eta{"tan_eta", 1, {}}, sliding{"sliding", 1, {}, true},
      normal{"normal", 3, {}}, pi{"i", 1, {}, true}, pj{"j", 1, {}, true};
  for (const ContactRecord& c : contacts) {
    if (c.is_wall()) continue;
    lines.emplace_back(c.i, c.j);
    fn.values.push_back(c.fn);
    ft.values.push_back(c.ft);
    tan_eta.values.push_back(c.tan_eta);
    sliding.values.push_back(c.sliding ? 1 : 0);
    normal.values.insert(normal.values.end(), {c.normal.x(), c.normal.y(), 0.0});
    pi.values.push_back(c.i);
    pj.values.push_back(c.j);
  }
  const std::string contacts_file = numbered("contacts", cycle, "vtp");
  const std::vector<VtkCellField> contact_fields{fn, ft, tan_eta, sliding, normal, pi, pj};
  write_lines_vtp((vtk_dir_ / contacts_file).string(), P.position, lines, contact_fields);
  contacts_pvd_->add(time, contacts_file);
}

}  // namespace sprat
