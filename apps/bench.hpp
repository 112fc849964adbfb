#pragma once
// `sprat bench ...`: benchmarks of the engine (thin over lib/bench).
//   sprat bench stability [SCENE] [--steps N] [--json]
//     largest stable Δt per scheme and law, in units of √(m_min/k_n)
//     (lib/bench/stability.hpp says how it is measured).
//   sprat bench accuracy [--out DIR] [--problem NAME]...
//     work–precision: wall time against error per scheme and Δt / rtol
//     (lib/bench/accuracy.hpp); writes DIR/workprecision.csv, prints the
//     Pareto front of each problem.
//   sprat bench throughput [--particles N]... [--steps K] [--json]
//     law-B particle-steps/s on the dense packing of the LAMMPS peer
//     (lib/bench/throughput.hpp), with contacts per particle and the phase split.
//   sprat bench speed [--n N]... [--law L]... [--threads T]... [--steps K] [--json] [--out DIR]
//     particle-steps/s per law, size and thread count on dense packings
//     (lib/bench/speed.hpp); writes DIR/speed.csv, prints a table.
#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace sprat::app {

struct BenchOptions {
  std::string scene;        // empty: the built-in 7 × 7 sample (that of tests/data/small.toml)
  int steps = 2000;         // steps per stability probe
  double tolerance = 0.01;  // bisection ends when f_unstable / f_stable − 1 < tolerance
  bool as_scene = false;    // keep the scene's damping and friction (default: undamped, frictionless)
  bool json = false;
  bool verbose = false;     // print every probe
};

// Registers `stability` as a subcommand of `bench`.
CLI::App* add_bench_stability(CLI::App& bench, BenchOptions& o);
int bench_stability(const BenchOptions& o);

struct AccuracyOptions {
  std::string out = "out/bench";
  std::vector<std::string> problems = {"hexagons", "cycle49", "cycle49b"};
  std::string table1 = "validation/scenes/table1.toml";  // the scene of problem "table1"
  bool force = false;
};
CLI::App* add_bench_accuracy(CLI::App& bench, AccuracyOptions& o);
int bench_accuracy(const AccuracyOptions& o);

struct ThroughputOptions {
  std::vector<std::size_t> particles = {400};
  int steps = 2000;
  int warmup = 200;
  std::string scheme = "verlet";
  std::uint64_t seed = 1;
  double pressure = 20.0;  // as ThroughputSettings::pressure
  std::string cache;  // empty: $TMPDIR/sprat-throughput (or /tmp/...); "none": no cache
  bool json = false;
};
CLI::App* add_bench_throughput(CLI::App& bench, ThroughputOptions& o);
int bench_throughput(const ThroughputOptions& o);

struct SpeedOptions {
  std::vector<std::size_t> sizes = {400, 1600, 6400, 25600};
  std::vector<std::string> laws = {"overlap_area", "spheropolygon"};
  std::vector<int> threads = {1, 2};
  int steps = 0;   // 0: 2e6 / N (at least 50)
  int warmup = 0;  // 0: steps / 10 (at least 20)
  std::string scheme = "verlet";
  std::string out = "out/bench";
  std::string cache;  // as ThroughputOptions::cache
  std::size_t tile = 1600;  // as SpeedSettings::tile
  bool quick = false;  // N = 400 and 1,600, 200 steps: a smoke run
  bool json = false;
};
CLI::App* add_bench_speed(CLI::App& bench, SpeedOptions& o);
int bench_speed(const SpeedOptions& o);

}  // namespace sprat::app
