#include "commands.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include <fmt/format.h>

#include "build_info.hpp"
#include "io/csv.hpp"
#include "io/micro_output.hpp"
#include "io/sample_file.hpp"
#include "io/scene.hpp"
#include "loading/collision.hpp"
#include "loading/protocol.hpp"
#include "measure/linear_fit.hpp"
#include "packing/sample.hpp"
#include "packing/voronoi.hpp"
#include "signals.hpp"

namespace sprat::app {

namespace fs = std::filesystem;

namespace {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string in_output_dir(const Scene& s, const std::string& out, const char* name) {
  return out.empty() ? (fs::path(s.output.dir) / name).string() : out;
}

void refuse_overwrite(const std::string& path, bool force) {
  if (!force && fs::exists(path)) throw UsageError(path + ": exists already (use --force to overwrite)");
}

void make_parent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) create_folder(parent.string());
}

std::string conventions(const Scene& s) {
  return fmt::format(
      "written by {}\n"
      "loading: {}\n"
      "stresses from wall forces, compression positive; sigma1 vertical (top/bottom), sigma2 horizontal\n"
      "strain: eps = -sym(F), F the least-squares displacement gradient of the RVE (centres within 10 l of the\n"
      "  centre, touching a grain or a wall when cycling starts); eps1 = eps_yy, eps2 = eps_xx, gamma = eps1 - eps2, eps_v = eps1 + eps2, omega = (F_xy - F_yx)/2\n"
      "walls: left and bottom fixed, right (sigma2 * height) and top (sigma1 * width) stress controlled",
      kBuildDescription, loading_formula(s.loading));
}

// A one-line progress report that rewrites itself (terminals only).
ProgressFn progress_line(bool enabled) {
  if (!enabled) return {};
  return [start = std::chrono::steady_clock::now()](const Progress& p) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = p.done > 0 ? elapsed * (1 - p.done) / p.done : 0;
    if (p.phase == "cycle")
      std::fprintf(stderr, "\r  cycle %d/%d  %.3g steps/s  ETA %.0f s   ", p.cycle, p.cycles, p.steps_per_second, eta);
    else
      std::fprintf(stderr, "\r  %s %3.0f%%  %.3g steps/s   ", p.phase.c_str(), 100 * p.done, p.steps_per_second);
    std::fflush(stderr);
  };
}

void end_progress_line(bool enabled) {
  if (enabled) std::fprintf(stderr, "\r%*s\r", 60, "");
}

void print_preparation(const PreparationReport& r) {
  const Measurement& m = r.final_state;
  std::cout << fmt::format(
      "prepared: {} steps ({:.4g} s simulated){}; p = {:.6g} N/m, q = {:.4g} N/m, Phi = {:.6g}, coordination = {:.4g}, "
      "E_kin = {:.3g} J (threshold {:.3g} J), {} grain(s) touching nothing stopped\n",
      r.steps, r.time, r.converged ? "" : " [kinetic energy did not fall below the threshold within max_time]", m.p, m.q,
      m.phi, m.coordination, r.kinetic_energy, r.kinetic_threshold, r.rattlers_stopped);
}

constexpr const char* kSeriesColumns[] = {
    "t", "sigma1", "sigma2", "p", "q", "eps_v", "gamma", "phi", "omega", "coordination", "n_s", "kinetic_energy",
    "E_rot", "E_normal", "E_tangential", "E_walls", "W_walls", "D_damping", "D_sliding", "D_walls", "residual"};
constexpr const char* kCycleColumns[] = {"N", "gamma_N", "eps_N", "phi_N", "omega_N", "n_s", "coordination",
                                         "W_walls", "D_damping", "D_sliding", "D_walls", "residual"};
constexpr const char* kTimingColumns[] = {"N", "wall_seconds", "steps", "steps_per_second"};

// timeseries.csv, cycles.csv, timing.csv of a run folder. A resumed run
// opens nothing until restore() has cut the files back to the checkpoint.
class RatchetOutput : public CycleObserver {
 public:
  enum class Mode { create, resume };
  RatchetOutput(const fs::path& dir, Mode mode) : dir_(dir) {
    if (mode == Mode::resume) return;
    series_ = CsvFile(path("timeseries.csv"), kSeriesColumns);
    cycles_ = CsvFile(path("cycles.csv"), kCycleColumns);
    timing_ = CsvFile(path("timing.csv"), kTimingColumns);
  }

  void save(CheckpointWriter& out) override {
    out.section("CSVS");
    for (CsvFile* f : {&series_, &cycles_, &timing_}) {
      f->sync();
      out.put(f->bytes());
    }
  }
  void restore(CheckpointReader& in) override {
    in.section("CSVS");
    const auto series = in.get<std::uint64_t>(), cycles = in.get<std::uint64_t>(), timing = in.get<std::uint64_t>();
    series_ = CsvFile::resume(path("timeseries.csv"), kSeriesColumns, series);
    cycles_ = CsvFile::resume(path("cycles.csv"), kCycleColumns, cycles);
    timing_ = CsvFile::resume(path("timing.csv"), kTimingColumns, timing);
  }

  void sample(const Measurement& m) override {
    const EnergyLedger& e = m.energy;
    series_.row({m.time, m.sigma1, m.sigma2, m.p, m.q, m.eps_v, m.gamma, m.phi, m.omega, m.coordination,
                 m.sliding_fraction, m.kinetic_energy, e.rotational, e.normal, e.tangential, e.wall_kinetic,
                 e.wall_work, e.damping, e.sliding, e.wall_damping, e.residual()});
  }
  void cycle_done(const CycleRow& r, double seconds, std::uint64_t steps) override {
    const Measurement& m = r.state;
    // Energy flows of this cycle alone.
    const EnergyLedger& e = m.energy;
    const EnergyLedger& s = r.start;
    cycles_.row({double(r.cycle), m.gamma, m.eps_v, m.phi, m.omega, m.sliding_fraction, m.coordination,
                 e.wall_work - s.wall_work, e.damping - s.damping, e.sliding - s.sliding,
                 e.wall_damping - s.wall_damping, e.residual() - s.residual()});
    timing_.row({double(r.cycle), seconds, double(steps), double(steps) / seconds});
    series_.flush();
    cycles_.flush();
    timing_.flush();
    rows_.push_back(r);
    seconds_ += seconds;
    steps_ += steps;
  }
  const std::vector<CycleRow>& rows() const { return rows_; }
  double steps_per_second() const { return seconds_ > 0 ? static_cast<double>(steps_) / seconds_ : 0.0; }

 private:
  std::string path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
  CsvFile series_, cycles_, timing_;
  std::vector<CycleRow> rows_;
  double seconds_ = 0;
  std::uint64_t steps_ = 0;
};

void print_cycle_table(const std::vector<CycleRow>& rows) {
  std::cout << fmt::format("{:>5} {:>14} {:>14} {:>12} {:>14} {:>8} {:>8}\n", "N", "gamma_N", "eps_N", "phi_N",
                           "omega_N", "n_s", "z");
  for (const CycleRow& r : rows) {
    const Measurement& m = r.state;
    std::cout << fmt::format("{:>5} {:>14.6e} {:>14.6e} {:>12.8f} {:>14.6e} {:>8.4f} {:>8.4f}\n", r.cycle, m.gamma,
                             m.eps_v, m.phi, m.omega, m.sliding_fraction, m.coordination);
  }
}

CheckpointSettings checkpoint_settings(const Scene& s, const fs::path& dir) {
  CheckpointSettings c;
  if (s.output.checkpoint_every > 0) c.run_dir = dir;
  c.every = s.output.checkpoint_every;
  c.keep = s.output.checkpoint_keep;
  c.stop = stop_flag();
  return c;
}

// The experiment into `dir`: the resolved scene, the preparation (unless the
// world holds a prepared sample already) and its result, the cycles.
std::unique_ptr<RatchetOutput> run_experiment(World& world, const Scene& scene, const fs::path& dir, bool prepare,
                                              const Options& o) {
  create_folder(dir.string());
  fs::remove_all(checkpoint_folder(dir));  // a fresh run: checkpoints of an earlier one would mix in
  write_text_file((dir / "scene.toml").string(), write_scene(scene, conventions(scene)));
  if (prepare) {
    const PreparationReport r = prepare_sample(world, scene, progress_line(o.progress));
    end_progress_line(o.progress);
    write_text_file((dir / "prepared.toml").string(), write_scene(snapshot_scene(scene, world)));
    if (!o.quiet) print_preparation(r);
  }
  auto out = std::make_unique<RatchetOutput>(dir, RatchetOutput::Mode::create);
  std::optional<MicroOutput> micro;  // [output] micro / vtk: micromechanics and ParaView files
  if (scene.output.micro || scene.output.vtk) micro.emplace(world, scene, dir);
  TeeObserver observers(*out, micro ? &*micro : nullptr);
  const StopOnSignal stop;
  run_cycles(world, scene, observers, progress_line(o.progress), checkpoint_settings(scene, dir));
  end_progress_line(o.progress);
  return out;
}

// The newest checkpoint of a run folder that reads back intact, or the one
// named. A damaged newest one is refused, naming the next older valid one.
CheckpointReader open_checkpoint(const fs::path& dir, const std::string& named) {
  if (!named.empty()) return CheckpointReader(named);
  const std::vector<fs::path> all = list_checkpoints(dir);
  if (all.empty())
    throw UsageError(dir.string() + ": no checkpoint in " + checkpoint_folder(dir).string() +
                     " (the run stopped before cycling began, or ran with [output] checkpoint_every = 0); start it "
                     "again with --force");
  try {
    return CheckpointReader(all.front());
  } catch (const CheckpointError& e) {
    for (std::size_t k = 1; k < all.size(); ++k) {
      try {
        (void)CheckpointReader(all[k]);
        throw UsageError(fmt::format("{}\nthe next older valid checkpoint is {}: resume from it with\n  sprat ratchet "
                                     "--resume {} --checkpoint {}",
                                     e.what(), all[k].string(), dir.string(), all[k].string()));
      } catch (const CheckpointError&) {
      }
    }
    throw UsageError(std::string(e.what()) + "\nno older valid checkpoint; start the run again with --force");
  }
}

int resume(const Options& o) {
  const fs::path dir = o.resume;
  Scene scene = load_scene((dir / "scene.toml").string());
  scene.output.dir = dir.string();
  CheckpointReader checkpoint = open_checkpoint(dir, o.checkpoint);
  World world = World::from_scene(scene);
  auto out = std::make_unique<RatchetOutput>(dir, RatchetOutput::Mode::resume);
  std::optional<MicroOutput> micro;
  if (scene.output.micro || scene.output.vtk) micro.emplace(world, scene, dir, MicroOutput::Mode::resume);
  TeeObserver observers(*out, micro ? &*micro : nullptr);
  const StopOnSignal stop;
  if (!o.quiet) std::cout << "resuming from " << checkpoint.path().string() << "\n";
  const std::optional<int> cycles = o.cycles >= 0 ? std::optional<int>(o.cycles) : std::nullopt;
  if (cycles && *cycles != scene.loading.cycles) {  // the folder's scene says how long the run is now
    scene.loading.cycles = *cycles;
    write_text_file((dir / "scene.toml").string(), write_scene(scene, conventions(scene)));
  }
  resume_cycles(world, scene, observers, checkpoint, cycles, progress_line(o.progress), checkpoint_settings(scene, dir));
  end_progress_line(o.progress);
  if (out->rows().empty())
    std::cout << "nothing to do: the checkpoint is at the end of the run (--cycles N extends it)\n";
  else if (!o.quiet)
    print_cycle_table(out->rows());
  return 0;
}

}  // namespace

int run_guarded(const std::function<int()>& command) {
  try {
    return command();
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const UsageError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const RunInterrupted& e) {
    const fs::path dir = e.checkpoint().parent_path().parent_path();
    std::cerr << "\n" << e.what() << "; checkpoint written: " << e.checkpoint().string()
              << "\nresume with: sprat ratchet --resume " << dir.string() << "\n";
    return 128 + e.signal();
  } catch (const CheckpointError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const InstabilityError& e) {
    std::cerr << "error: " << e.what() << "\n(the results written so far are kept)\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

int pack(const Options& o) {
  const Scene scene = load_scene(o.scene);
  if (!scene.sample) throw UsageError(o.scene + ": `sprat pack` needs a [sample] table (the scene lists explicit particles)");
  const std::string path = in_output_dir(scene, o.out, "sample.toml");
  refuse_overwrite(path, o.force);
  Scene sample = scene;
  sample.particles = scene_particles(scene);
  sample.walls.position = enclosing_walls(sample.particles);
  sample.sample.reset();
  (void)World::from_scene(sample);  // validates every polygon before anything is written
  make_parent(path);
  write_text_file(path, write_scene(sample));
  if (o.stats) {
    VoronoiSettings v{scene.sample->cells_x, scene.sample->cells_y, scene.sample->cell_size, scene.sample->seed,
                      scene.sample->jitter};
    const VoronoiStats st = voronoi_stats(periodic_voronoi(v), v.cell_size);
    std::cout << fmt::format(
        "{{\"cells\": {}, \"mean_edges\": {}, \"fraction_4_to_8\": {}, \"area_mean\": {}, \"area_variance\": {}, "
        "\"sample\": \"{}\"}}\n",
        v.cells_x * v.cells_y, st.mean_edges, st.fraction_4_to_8, st.area_mean, st.area_variance, path);
  } else {
    std::cout << "wrote " << path << "\n";
  }
  return 0;
}

int prepare(const Options& o) {
  const Scene scene = load_scene(o.scene);
  const std::string path = in_output_dir(scene, o.out, "prepared.toml");
  refuse_overwrite(path, o.force);
  World world = World::from_scene(scene);
  const PreparationReport r = prepare_sample(world, scene, progress_line(o.progress));
  end_progress_line(o.progress);
  make_parent(path);
  write_text_file(path, write_scene(snapshot_scene(scene, world)));
  print_preparation(r);
  std::cout << "wrote " << path << "\n";
  return 0;
}

int ratchet(const Options& o) {
  if (!o.resume.empty()) {
    if (!o.scene.empty() || !o.sample.empty() || !o.out.empty() || o.force)
      throw UsageError("--resume DIR takes the scene from DIR/scene.toml: give no SCENE, --sample, --out or --force");
    return resume(o);
  }
  if (!o.checkpoint.empty()) throw UsageError("--checkpoint FILE goes with --resume DIR");
  if (o.scene.empty()) throw UsageError("`sprat ratchet` needs a SCENE file (or --resume DIR)");
  Scene scene = load_scene(o.scene);
  if (o.cycles >= 0) scene.loading.cycles = o.cycles;
  if (!o.out.empty()) scene.output.dir = o.out;
  if (!o.sample.empty()) scene = with_sample(scene, load_scene(o.sample));
  if (!scene.walls.enabled) throw UsageError(o.scene + ": `sprat ratchet` needs walls ([walls] enabled = true)");
  World world = World::from_scene(scene);  // every input error surfaces before the output folder is touched

  const fs::path dir = scene.output.dir;
  for (const char* f : {"cycles.csv", "timeseries.csv", "timing.csv", "scene.toml"})
    if (!o.force && fs::exists(dir / f))
      throw UsageError((dir / f).string() + ": results exist already (use --force to overwrite)");
  const auto out = run_experiment(world, scene, dir, /*prepare=*/o.sample.empty(), o);
  if (!o.quiet) print_cycle_table(out->rows());
  return 0;
}

int collide(const Options& o) {
  Scene scene = load_scene(o.scene);
  if (scene.particles.size() < 2)
    throw UsageError(o.scene + ": `sprat collide` needs at least 2 [[particle]] entries");
  // Walls only where the scene places them: a box fitted around colliding
  // particles would take part in the collision.
  if (!scene.walls.position) scene.walls.enabled = false;
  World world = World::from_scene(scene);
  const CollisionReport r = run_collision(world, o.max_time);
  const EnergyLedger& b = r.before;
  const EnergyLedger& a = r.after;
  if (o.json) {
    std::cout << fmt::format(
        "{{\"touched\": {}, \"separated\": {}, \"energy_before\": {}, \"energy_after\": {}, "
        "\"relative_energy_change\": {}, \"restitution\": {}, \"contact_duration\": {}, "
        "\"translational_before\": {}, \"translational_after\": {}, \"rotational_before\": {}, "
        "\"rotational_after\": {}, \"elastic_after\": {}, \"dissipated_damping\": {}, \"dissipated_sliding\": {}, "
        "\"momentum_change\": [{}, {}], \"angular_momentum_change\": {}, \"time\": {}, \"steps\": {}, \"dt\": {}}}\n",
        r.touched, r.separated, r.energy_before, r.energy_after, r.relative_energy_change, r.restitution,
        r.contact_duration, b.translational, a.translational, b.rotational, a.rotational, a.normal + a.tangential,
        a.damping - b.damping, a.sliding - b.sliding, r.momentum_change.x(), r.momentum_change.y(),
        r.angular_momentum_change, r.time, r.steps, world.dt());
  } else {
    std::cout << fmt::format("{:<22} {:>16} {:>16}\n", "energy (J)", "before", "after");
    std::cout << fmt::format("{:<22} {:>16.9e} {:>16.9e}\n", "translational", b.translational, a.translational);
    std::cout << fmt::format("{:<22} {:>16.9e} {:>16.9e}\n", "rotational", b.rotational, a.rotational);
    std::cout << fmt::format("{:<22} {:>16.9e} {:>16.9e}\n", "elastic (n + t)", b.normal + b.tangential,
                             a.normal + a.tangential);
    std::cout << fmt::format("{:<22} {:>16.9e} {:>16.9e}\n", "total", r.energy_before, r.energy_after);
    std::cout << fmt::format("relative energy change {:.6e}; dissipated by damping {:.6e} J, by sliding {:.6e} J\n",
                             r.relative_energy_change, a.damping - b.damping, a.sliding - b.sliding);
    std::cout << fmt::format("restitution {:.6f}; contact duration {:.6e} s ({} steps of {:.3e} s)\n", r.restitution,
                             r.contact_duration, r.steps, world.dt());
    std::cout << fmt::format("momentum change ({:.3e}, {:.3e}) kg m/s; angular momentum change {:.3e} kg m²/s\n",
                             r.momentum_change.x(), r.momentum_change.y(), r.angular_momentum_change);
    if (!r.touched) std::cout << "the particles never touched within --max-time\n";
    else if (!r.separated) std::cout << "the particles were still in contact at --max-time\n";
  }
  return 0;
}

namespace {

struct ModelSummary {
  std::string model;
  int cycles = 0;
  LinearFit rate, compaction;  // slopes of γ_N and Φ_N over the last half of the cycles
  double residual_per_cycle = 0, wall_work_per_cycle = 0;
  double coordination = 0, steps_per_second = 0;
};

ModelSummary summarise(const std::string& model, const RatchetOutput& out) {
  ModelSummary m;
  m.model = model;
  const auto& rows = out.rows();
  m.cycles = static_cast<int>(rows.size());
  std::vector<double> n, gamma, phi;
  for (const CycleRow& r : rows) {
    m.residual_per_cycle += r.state.energy.residual() - r.start.residual();
    m.wall_work_per_cycle += r.state.energy.wall_work - r.start.wall_work;
    if (2 * r.cycle > m.cycles) {  // the last half
      n.push_back(r.cycle);
      gamma.push_back(r.state.gamma);
      phi.push_back(r.state.phi);
    }
  }
  if (m.cycles > 0) {
    m.residual_per_cycle /= m.cycles;
    m.wall_work_per_cycle /= m.cycles;
    m.coordination = rows.back().state.coordination;
  }
  m.rate = fit_line(n, gamma);
  m.compaction = fit_line(n, phi);
  m.steps_per_second = out.steps_per_second();
  return m;
}

// The scene of one model: law and tangential part set; law B grains are the
// cells eroded and swept by compare.radius · ℓ.
Scene model_scene(const Scene& base, const std::string& model) {
  Scene s = base;
  const auto slash = model.find('/');
  s.contact.law = model.substr(0, slash);
  s.contact.tangential = model.substr(slash + 1);
  if (s.sample) s.sample->radius = s.contact.law == "spheropolygon" ? base.compare.radius * s.sample->cell_size : 0.0;
  return s;
}

}  // namespace

int compare(const Options& o) {
  Scene base = load_scene(o.scene);
  if (o.cycles >= 0) base.loading.cycles = o.cycles;
  if (!o.out.empty()) base.output.dir = o.out;
  if (!base.sample) throw UsageError(o.scene + ": `sprat compare` needs a [sample] table (each law gets its own grains)");
  if (!base.walls.enabled) throw UsageError(o.scene + ": `sprat compare` needs walls ([walls] enabled = true)");
  const fs::path dir = base.output.dir;
  if (!o.force && fs::exists(dir / "compare.csv"))
    throw UsageError((dir / "compare.csv").string() + ": results exist already (use --force to overwrite)");
  // Every model's scene is checked before anything runs or is written.
  std::vector<Scene> scenes;
  for (const std::string& model : base.compare.models) {
    scenes.push_back(model_scene(base, model));
    (void)World::from_scene(scenes.back());
  }
  create_folder(dir.string());
  write_text_file((dir / "scene.toml").string(), write_scene(base, conventions(base)));
  std::vector<ModelSummary> summaries;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    const std::string& model = base.compare.models[k];
    std::string name = model;
    std::replace(name.begin(), name.end(), '/', '-');
    const fs::path sub = dir / name;
    Scene& scene = scenes[k];
    scene.output.dir = sub.string();
    if (!o.quiet) std::cout << "== " << model << "\n";
    World world = World::from_scene(scene);
    summaries.push_back(summarise(model, *run_experiment(world, scene, sub, /*prepare=*/true, o)));
  }
  CsvFile csv((dir / "compare.csv").string(),
              {"model", "cycles", "rate", "rate_stderr", "phi_per_cycle", "residual_per_cycle",
               "wall_work_per_cycle", "coordination", "steps_per_second"});
  for (const ModelSummary& m : summaries)
    csv.row(m.model, {double(m.cycles), m.rate.slope, m.rate.slope_error, m.compaction.slope, m.residual_per_cycle,
                      m.wall_work_per_cycle, m.coordination, m.steps_per_second});
  csv.flush();
  std::cout << fmt::format("\n{:<30} {:>6} {:>22} {:>13} {:>13} {:>8} {:>10}\n", "model", "cycles",
                           "rate dgamma/dN (+-se)", "dPhi/dN", "residual/cyc", "z", "steps/s");
  for (const ModelSummary& m : summaries)
    std::cout << fmt::format("{:<30} {:>6} {:>11.3e} +-{:>8.1e} {:>13.3e} {:>13.3e} {:>8.3f} {:>10.4g}\n", m.model,
                             m.cycles, m.rate.slope, m.rate.slope_error, m.compaction.slope, m.residual_per_cycle,
                             m.coordination, m.steps_per_second);
  std::cout << "rates: slope of gamma_N over the last half of the cycles; residual in J per cycle; files in "
            << dir.string() << "\n";
  return 0;
}

}  // namespace sprat::app
