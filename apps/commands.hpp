#pragma once
// The subcommands of `sprat`, one function each.
#include <functional>
#include <optional>
#include <string>

namespace sprat::app {

struct Options {
  std::string scene, sample, out;
  std::string resume, checkpoint;  // `sprat ratchet --resume DIR [--checkpoint FILE]`
  int cycles = -1;  // < 0: keep the scene's value
  double max_time = 1.0;
  bool json = false;
  bool stats = false, force = false, quiet = false, progress = false;
};

// Runs a command, turning sprat's exceptions into messages and exit codes.
int run_guarded(const std::function<int()>& command);

int pack(const Options& o);
int prepare(const Options& o);
int ratchet(const Options& o);
int collide(const Options& o);
int compare(const Options& o);

}  // namespace sprat::app
