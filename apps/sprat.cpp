// The `sprat` command: thin wiring of the library's pieces into subcommands.
// Exit codes: 0 success, 1 runtime failure (I/O), 2 bad input.
#include <unistd.h>


#include <CLI/CLI.hpp>

#include "bench.hpp"
#include "build_info.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sprat: 2D discrete-element simulation of polygonal grains under cyclic loading"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(sprat::app::kBuildDescription),
                       "print the version, compiler, build type and instruction set, and exit");
  sprat::app::Options opt;

  auto* pack = app.add_subcommand("pack", "generate the Voronoi sample of a scene and write it as a scene file");
  pack->add_option("scene", opt.scene, "scene file (TOML)")->required();
  pack->add_flag("--stats", opt.stats, "print Voronoi statistics as JSON (edges, areas in units of l^2, l^4)");
  pack->add_option("-o,--out", opt.out, "sample file to write (default: OUTPUT_DIR/sample.toml)");
  pack->add_flag("--force", opt.force, "overwrite an existing file");

  auto* prepare = app.add_subcommand("prepare", "deposit and isotropically compress a sample; write the prepared sample");
  prepare->add_option("scene", opt.scene, "scene file (TOML)")->required();
  prepare->add_option("-o,--out", opt.out, "prepared-sample file to write (default: OUTPUT_DIR/prepared.toml)");
  prepare->add_flag("--force", opt.force, "overwrite an existing file");

  auto* ratchet = app.add_subcommand("ratchet", "prepare (or load) a sample and apply the load cycles");
  ratchet->add_option("scene", opt.scene, "scene file (TOML)");
  ratchet->add_option("--resume", opt.resume, "continue the run in this output folder from its newest valid checkpoint");
  ratchet->add_option("--checkpoint", opt.checkpoint, "with --resume: this checkpoint file instead of the newest");
  ratchet->add_option("--sample", opt.sample, "prepared sample from `sprat prepare` (skips preparation)");
  ratchet->add_option("--cycles", opt.cycles, "override [loading] cycles")->check(CLI::NonNegativeNumber);
  ratchet->add_option("--out", opt.out, "override [output] dir");
  ratchet->add_flag("--force", opt.force, "overwrite results already in the output folder");
  ratchet->add_flag("--quiet", opt.quiet, "no progress line and no table");

  auto* collide = app.add_subcommand("collide", "run a few explicit particles until they have met and separated");
  collide->add_option("scene", opt.scene, "scene file with [[particle]] entries")->required();
  collide->add_flag("--json", opt.json, "print the report as JSON");
  collide->add_option("--max-time", opt.max_time, "give up after this simulated time, s (default 1)")->check(CLI::PositiveNumber);

  auto* compare = app.add_subcommand("compare", "run the same experiment once per contact model ([compare] models)");
  compare->add_option("scene", opt.scene, "scene file with a [sample] table")->required();
  compare->add_option("--cycles", opt.cycles, "override [loading] cycles")->check(CLI::NonNegativeNumber);
  compare->add_option("--out", opt.out, "override [output] dir");
  compare->add_flag("--force", opt.force, "overwrite results already in the output folder");
  compare->add_flag("--quiet", opt.quiet, "no progress line");

  auto* bench = app.add_subcommand("bench", "benchmarks of the engine");
  bench->require_subcommand(1);
  sprat::app::BenchOptions bench_opt;
  auto* bench_stability = sprat::app::add_bench_stability(*bench, bench_opt);
  sprat::app::AccuracyOptions accuracy_opt;
  auto* bench_accuracy = sprat::app::add_bench_accuracy(*bench, accuracy_opt);
  sprat::app::ThroughputOptions throughput_opt;
  auto* bench_throughput = sprat::app::add_bench_throughput(*bench, throughput_opt);
  sprat::app::SpeedOptions speed_opt;
  auto* bench_speed = sprat::app::add_bench_speed(*bench, speed_opt);

  CLI11_PARSE(app, argc, argv);
  opt.progress = isatty(STDERR_FILENO) && !opt.quiet;
  if (pack->parsed()) return sprat::app::run_guarded([&] { return sprat::app::pack(opt); });
  if (prepare->parsed()) return sprat::app::run_guarded([&] { return sprat::app::prepare(opt); });
  if (compare->parsed()) return sprat::app::run_guarded([&] { return sprat::app::compare(opt); });
  if (bench_stability->parsed()) return sprat::app::run_guarded([&] { return sprat::app::bench_stability(bench_opt); });
  if (bench_accuracy->parsed()) return sprat::app::run_guarded([&] { return sprat::app::bench_accuracy(accuracy_opt); });
  if (bench_speed->parsed()) return sprat::app::run_guarded([&] { return sprat::app::bench_speed(speed_opt); });
  if (bench_throughput->parsed())
    return sprat::app::run_guarded([&] { return sprat::app::bench_throughput(throughput_opt); });
  if (collide->parsed()) return sprat::app::run_guarded([&] { return sprat::app::collide(opt); });
  return sprat::app::run_guarded([&] { return sprat::app::ratchet(opt); });
}
