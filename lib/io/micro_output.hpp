#pragma once
// The micromechanics files of a cyclic run (`[output] micro`, `vtk`), written
// beside the files of `sprat ratchet` by an observer of run_cycles. Its
// measurements come from lib/measure/micromechanics.hpp; README (`sprat
// ratchet`) lists every file and column.
//
// What happens when:
//   construction (start of cycling): snapshot 0 — contacts, distributions,
//     particles (zero displacement), VTK;
//   every time-series sample (output.every steps, micro only): the sliding
//     contacts of the current half-cycle are collected, the plastic slip of
//     every touching pair advanced, tracked contacts written;
//   end of each half-cycle: fabric.csv and sliding_orientation.csv rows;
//   end of cycle 1: the tracked contacts are chosen;
//   end of every micro_every-th cycle: a snapshot.
// A half-cycle runs over t ∈ (h t0, (h+1) t0] (counted in steps as run_cycles
// does); even h load (|q| grows), odd h unload. Sliding is seen only at sample times, so a contact that slides
// between two samples only is missed: output.every sets the resolution.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "io/vtk_files.hpp"
#include "loading/protocol.hpp"
#include "measure/micromechanics.hpp"

namespace sprat {

class MicroOutput : public CycleObserver {
 public:
  // create: call right before run_cycles, the state now is the start of
  // cycling; creates dir/micro and/or dir/vtk and writes snapshot 0.
  // resume: writes nothing until restore() has read the state and cut the
  // files back to the checkpoint.
  enum class Mode { create, resume };
  MicroOutput(const World& world, const Scene& scene, const std::filesystem::path& dir, Mode mode = Mode::create);

  void sample(const Measurement& m) override;
  void cycle_done(const CycleRow& r, double wall_seconds, std::uint64_t steps) override;
  // Checkpoints: references, the half-cycle being collected, slip, the
  // cycle-1 buffer, tracked pairs, file cursors and .pvd entries.
  void save(CheckpointWriter& out) override;
  void restore(CheckpointReader& in) override;

  const std::vector<std::pair<int, int>>& tracked() const { return tracked_; }

 private:
  struct TrackRow {
    double t;
    int cycle, i, j;
    bool touching;
    double fn, ft, tan_eta;
    bool sliding;
    double xi;
  };
  void observe(double time);
  void close_half_cycle();
  void snapshot(const World& world, int cycle, double time);
  void write_contacts(const std::vector<ContactRecord>& contacts, int cycle);
  void write_particles(const World& world, const std::vector<ContactRecord>& contacts, int cycle);
  void write_vtk(const World& world, const std::vector<ContactRecord>& contacts, int cycle, double time);
  void write_track_row(const TrackRow& r);
  static std::array<double, 10> track_columns(const TrackRow& r);  // as the CSV columns
  static TrackRow track_row(const std::array<double, 10>& columns);
  std::string micro_file(const char* name) const { return (micro_dir_ / name).string(); }
  int half_cycle_of() const;

  const World& world_;
  std::filesystem::path micro_dir_, vtk_dir_;
  bool micro_, vtk_;
  int every_, tracked_count_;
  double mu_, period_;
  std::uint64_t start_step_, steps_per_cycle_;
  std::uint64_t last_observed_step_ = ~std::uint64_t{0};

  // Reference states: start of cycling, start of the current cycle.
  std::vector<Vec2> start_position_, cycle_position_;
  std::vector<double> start_angle_, cycle_angle_;

  // The half-cycle being collected.
  int half_ = 0;
  bool half_seen_ = false;
  std::map<std::pair<int, int>, Vec2> sliding_in_half_;  // normal when first seen sliding
  std::vector<Vec2> last_normals_;                        // touching particle pairs at the last sample
  double last_coordination_ = 0;

  SlipTracker slip_;
  std::map<std::pair<int, int>, int> first_cycle_sliding_;  // samples at which each pair slid in cycle 1
  std::vector<TrackRow> first_cycle_rows_;
  std::vector<std::pair<int, int>> tracked_;
  bool tracked_chosen_ = false;

  std::optional<CsvFile> distributions_, fabric_, orientation_, tracks_;
  std::optional<PvdCollection> particles_pvd_, contacts_pvd_;
};

// Passes every call on to `first` and then, when given, to `second`.
class TeeObserver : public CycleObserver {
 public:
  TeeObserver(CycleObserver& first, CycleObserver* second) : first_(first), second_(second) {}
  void sample(const Measurement& m) override {
    first_.sample(m);
    if (second_) second_->sample(m);
  }
  void cycle_done(const CycleRow& r, double wall_seconds, std::uint64_t steps) override {
    first_.cycle_done(r, wall_seconds, steps);
    if (second_) second_->cycle_done(r, wall_seconds, steps);
  }
  void save(CheckpointWriter& out) override {
    first_.save(out);
    if (second_) second_->save(out);
  }
  void restore(CheckpointReader& in) override {
    first_.restore(in);
    if (second_) second_->restore(in);
  }

 private:
  CycleObserver& first_;
  CycleObserver* second_;
};

}  // namespace sprat
