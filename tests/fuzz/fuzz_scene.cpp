// libFuzzer target: the TOML scene parser on arbitrary bytes. Built only with
// SPRAT_FUZZ=ON (scripts/fuzz). The contract checked:
//  * parse_scene either returns a Scene or throws SceneError, whose message
//    starts with "FILE:LINE:" (LINE ≥ 1) — never another exception, a crash,
//    a hang or undefined behaviour (ASan + UBSan);
//  * an accepted scene survives write_scene: the written text parses again
//    and writes to the same text (the documented exact round trip).
// A crashing input goes into tests/test_bad_input.cpp as a regression test.
#include <cctype>
#include <cstdint>
#include <string>

#include "fuzz_input.hpp"
#include "io/scene.hpp"

using sprat::fuzz::check;

namespace {

const std::string kSource = "fuzz.toml";

// "fuzz.toml:LINE:" with LINE a positive number.
bool names_file_and_line(const std::string& msg) {
  if (msg.rfind(kSource + ":", 0) != 0) return false;
  std::size_t k = kSource.size() + 1, digits = 0;
  long line = 0;
  while (k < msg.size() && std::isdigit(static_cast<unsigned char>(msg[k])) && digits < 12)
    line = 10 * line + (msg[k++] - '0'), ++digits;
  return digits > 0 && line >= 1 && k < msg.size() && msg[k] == ':';
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sprat::Scene scene;
  try {
    scene = sprat::parse_scene(text, kSource);
  } catch (const sprat::SceneError& e) {
    check(names_file_and_line(e.what()), "SceneError does not start with FILE:LINE:");
    return 0;
  }
  const std::string written = sprat::write_scene(scene);
  sprat::Scene again;
  try {
    again = sprat::parse_scene(written, kSource);
  } catch (const sprat::SceneError& e) {
    std::fprintf(stderr, "%s\n--- written:\n%s\n", e.what(), written.c_str());
    sprat::fuzz::fail("write_scene wrote a scene that does not parse");
  }
  check(sprat::write_scene(again) == written, "write_scene → parse_scene → write_scene is not exact");
  return 0;
}
