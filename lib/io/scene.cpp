// Scene files: TOML → Scene with strict validation, and Scene → TOML.
//
// Reading goes through a small TableReader per TOML table. Every read
// registers its key, so the "expected one of" list of an unknown-key error is
// always exactly the set of keys the reader understands. Errors name
// "FILE:LINE: key: what was expected".
//
// Writing does not use toml++'s printer: with GCC it prints doubles with 17
// significant digits (0.1 → 0.10000000000000001). fmt's "{}" gives the
// shortest string that round-trips, which is both exact and readable.
#include "io/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <span>
#include <sstream>
#include <string_view>
#include <toml++/toml.h>

namespace sprat {
namespace {

using namespace std::string_view_literals;

// ---------------------------------------------------------------------------
// Allowed values of the string enums: adding a law or a scheme is one line.
constexpr std::array kContactLaws{"overlap_area"sv, "spheropolygon"sv};
constexpr std::array kTangentialModels{"cundall_strack"sv, "anchored"sv, "none"sv};
constexpr std::array kIntegratorSchemes{"gear5"sv, "gear4"sv, "verlet"sv, "cvode_adams"sv, "cvode_bdf"sv};
constexpr std::array kLoadingModes{"decrease"sv, "increase"sv};

// Number of walls (left, right, bottom, top); a spring to wall w has j = -1 - w.
constexpr int kWallCount = 4;

// ---------------------------------------------------------------------------
// Error reporting.

std::string join(std::span<const std::string_view> items) {
  std::string out;
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (k) out += ", ";
    out += items[k];
  }
  return out;
}

std::string quoted_list(std::span<const std::string_view> items) {
  std::string out;
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (k) out += ", ";
    out += fmt::format("\"{}\"", items[k]);
  }
  return out;
}

std::string_view type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return n.is_array_of_tables() ? "array of tables" : "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    default: return "nothing";
  }
}

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// Lower/upper bounds of a floating-point key.
struct Bound {
  enum class Lo { none, gt, ge } lo = Lo::none;
  double lo_v = 0.0;
  bool has_hi = false;
  double hi_v = 0.0;
};
Bound any() { return {}; }
Bound gt(double v) { return {Bound::Lo::gt, v, false, 0.0}; }
Bound ge(double v) { return {Bound::Lo::ge, v, false, 0.0}; }
Bound in(double lo, double hi) { return {Bound::Lo::ge, lo, true, hi}; }

struct Context {
  std::string source;

  [[noreturn]] void fail(int line, const std::string& msg) const {
    throw SceneError(fmt::format("{}:{}: {}", source, line, msg));
  }
  [[noreturn]] void fail(const toml::node& n, const std::string& msg) const { fail(line_of(n), msg); }

  // A finite number (integers accepted).
  double number(const toml::node& n, const std::string& name) const {
    double v;
    if (auto f = n.as_floating_point()) {
      v = f->get();
    } else if (auto i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      fail(n, fmt::format("{}: expected a number, got {}", name, type_name(n)));
    }
    if (!std::isfinite(v)) fail(n, fmt::format("{}: must be finite, got {}", name, v));
    return v;
  }

  double number(const toml::node& n, const std::string& name, const Bound& b) const {
    const double v = number(n, name);
    const bool lo_ok = b.lo == Bound::Lo::none || (b.lo == Bound::Lo::gt ? v > b.lo_v : v >= b.lo_v);
    const bool hi_ok = !b.has_hi || v <= b.hi_v;
    if (lo_ok && hi_ok) return v;
    if (b.has_hi) fail(n, fmt::format("{}: must be in [{}, {}], got {}", name, b.lo_v, b.hi_v, v));
    fail(n, fmt::format("{}: must be {} {}, got {}", name, b.lo == Bound::Lo::gt ? ">" : "≥", b.lo_v, v));
  }

  std::int64_t integer(const toml::node& n, const std::string& name, std::int64_t lo,
                       std::int64_t hi) const {
    auto i = n.as_integer();
    if (!i) fail(n, fmt::format("{}: expected an integer, got {}", name, type_name(n)));
    const std::int64_t v = i->get();
    if (v < lo) fail(n, fmt::format("{}: must be ≥ {}, got {}", name, lo, v));
    if (v > hi) fail(n, fmt::format("{}: must be ≤ {}, got {}", name, hi, v));
    return v;
  }

  Vec2 vec2(const toml::node& n, const std::string& name) const {
    auto a = n.as_array();
    if (!a) fail(n, fmt::format("{}: expected an array of 2 numbers [x, y], got {}", name, type_name(n)));
    if (a->size() != 2)
      fail(n, fmt::format("{}: expected an array of 2 numbers [x, y], got an array of {} element(s)",
                          name, a->size()));
    return {number(*a->get(0), name + "[0]"), number(*a->get(1), name + "[1]")};
  }
};

constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
constexpr std::int64_t kIntMin = std::numeric_limits<int>::min();

// Reads the keys of one TOML table; finish() rejects the keys nobody read.
class TableReader {
 public:
  TableReader(const Context& ctx, const toml::table& t, std::string path)
      : ctx_(ctx), t_(t), path_(std::move(path)) {}

  const Context& ctx() const { return ctx_; }
  int line() const { return line_of(t_); }
  int key_line(std::string_view key) const {  // of the key if present, else of the table
    const toml::node* n = t_.get(key);
    return n ? line_of(*n) : line();
  }
  std::string name(std::string_view key) const { return fmt::format("{}.{}", path_, key); }

  // Registers key as known and returns its node, if present.
  const toml::node* find(std::string_view key) {
    known_.push_back(key);
    return t_.get(key);
  }
  const toml::node& require(std::string_view key) {
    const toml::node* n = find(key);
    if (!n) ctx_.fail(t_, fmt::format("{}: missing required key '{}'", path_, key));
    return *n;
  }

  void number(std::string_view key, double& out, const Bound& b) {
    if (auto n = find(key)) out = ctx_.number(*n, name(key), b);
  }
  void number(std::string_view key, std::optional<double>& out, const Bound& b) {
    if (auto n = find(key)) out = ctx_.number(*n, name(key), b);
  }
  void integer(std::string_view key, int& out, std::int64_t lo, std::int64_t hi = kIntMax) {
    if (auto n = find(key)) out = static_cast<int>(ctx_.integer(*n, name(key), lo, hi));
  }
  void integer(std::string_view key, std::uint64_t& out) {
    if (auto n = find(key))
      out = static_cast<std::uint64_t>(
          ctx_.integer(*n, name(key), 0, std::numeric_limits<std::int64_t>::max()));
  }
  void boolean(std::string_view key, bool& out) {
    if (auto n = find(key)) {
      auto b = n->as_boolean();
      if (!b) ctx_.fail(*n, fmt::format("{}: expected a boolean, got {}", name(key), type_name(*n)));
      out = b->get();
    }
  }
  void string(std::string_view key, std::string& out, bool non_empty = false) {
    if (auto n = find(key)) {
      auto s = n->as_string();
      if (!s) ctx_.fail(*n, fmt::format("{}: expected a string, got {}", name(key), type_name(*n)));
      if (non_empty && s->get().empty()) ctx_.fail(*n, fmt::format("{}: must not be empty", name(key)));
      out = s->get();
    }
  }
  void choice(std::string_view key, std::string& out, std::span<const std::string_view> allowed) {
    if (auto n = find(key)) {
      auto s = n->as_string();
      if (!s)
        ctx_.fail(*n, fmt::format("{}: expected a string (one of {}), got {}", name(key),
                                  quoted_list(allowed), type_name(*n)));
      if (std::find(allowed.begin(), allowed.end(), s->get()) == allowed.end())
        ctx_.fail(*n, fmt::format("{}: unknown value \"{}\" (expected one of: {})", name(key), s->get(),
                                  quoted_list(allowed)));
      out = s->get();
    }
  }
  void vec2(std::string_view key, Vec2& out) {
    if (auto n = find(key)) out = ctx_.vec2(*n, name(key));
  }

  // Rejects every key that was not read.
  void finish() const {
    for (auto&& [k, v] : t_) {
      if (std::find(known_.begin(), known_.end(), k.str()) != known_.end()) continue;
      ctx_.fail(static_cast<int>(k.source().begin.line),
                fmt::format("unknown {} '{}' (expected one of: {})",
                            v.is_table() || v.is_array_of_tables() ? "table" : "key",
                            name(k.str()), join(known_)));
    }
  }

 private:
  const Context& ctx_;
  const toml::table& t_;
  std::string path_;
  std::vector<std::string_view> known_;
};

// ---------------------------------------------------------------------------
// The tables.

void read_contact(TableReader& r, ContactSettings& c) {
  r.choice("law", c.law, kContactLaws);
  r.choice("tangential", c.tangential, kTangentialModels);
  r.number("k_n", c.k_n, gt(0));
  r.number("k_t", c.k_t, ge(0));
  r.number("mu", c.mu, ge(0));
  r.number("gamma_n", c.gamma_n, ge(0));
  r.number("gamma_t", c.gamma_t, ge(0));
  r.number("lc_factor", c.lc_factor, gt(0));
}

void read_integrator(TableReader& r, IntegratorSettings& s) {
  r.choice("scheme", s.scheme, kIntegratorSchemes);
  r.number("dt", s.dt, gt(0));
  r.number("dt_factor", s.dt_factor, gt(0));
  r.number("rtol", s.rtol, gt(0));
  r.number("atol", s.atol, gt(0));
  r.boolean("event_restart", s.event_restart);
  s.event_restart_line = r.key_line("event_restart");
}

void read_material(TableReader& r, MaterialSettings& m) { r.number("density", m.density, gt(0)); }

void read_sample(TableReader& r, SampleSettings& s) {
  r.integer("cells_x", s.cells_x, 1);
  r.integer("cells_y", s.cells_y, 1);
  r.number("cell_size", s.cell_size, gt(0));
  r.integer("seed", s.seed);
  r.number("radius", s.radius, ge(0));
  s.line = r.key_line("radius");
  r.number("jitter", s.jitter, in(0, 1));
  r.number("spacing", s.spacing, ge(1));
}

void read_particle(TableReader& r, ParticleSpec& p) {
  p.line = r.line();
  const toml::node& vn = r.require("vertices");
  const std::string vname = r.name("vertices");
  auto va = vn.as_array();
  if (!va) r.ctx().fail(vn, fmt::format("{}: expected an array of [x, y] pairs, got {}", vname, type_name(vn)));
  if (va->empty()) r.ctx().fail(vn, fmt::format("{}: must have at least 1 vertex, got 0", vname));
  p.vertices.clear();
  p.vertices.reserve(va->size());
  for (std::size_t k = 0; k < va->size(); ++k)
    p.vertices.push_back(r.ctx().vec2(*va->get(k), fmt::format("{}[{}]", vname, k)));
  r.number("radius", p.radius, ge(0));
  r.vec2("velocity", p.velocity);
  r.number("angular_velocity", p.angular_velocity, any());
}

void read_gravity(TableReader& r, GravitySettings& g) {
  r.boolean("enabled", g.enabled);
  r.vec2("g", g.g);
}

void read_walls(TableReader& r, WallSettings& w) {
  r.boolean("enabled", w.enabled);
  r.number("gamma_b", w.gamma_b, ge(0));
  r.number("mass_factor", w.mass_factor, gt(0));
  r.number("mu", w.mu, ge(0));
  if (auto n = r.find("position")) {
    const std::string name = r.name("position");
    auto a = n->as_array();
    if (!a || a->size() != 4)
      r.ctx().fail(*n, fmt::format("{}: expected an array of 4 numbers [left, right, bottom, top], got {}",
                                   name, a ? fmt::format("an array of {} element(s)", a->size())
                                           : std::string(type_name(*n))));
    std::array<double, 4> p{};
    for (std::size_t k = 0; k < 4; ++k) p[k] = r.ctx().number(*a->get(k), fmt::format("{}[{}]", name, k));
    if (!(p[0] < p[1]))
      r.ctx().fail(*n, fmt::format("{}: must have left < right, got left = {}, right = {}", name, p[0], p[1]));
    if (!(p[2] < p[3]))
      r.ctx().fail(*n, fmt::format("{}: must have bottom < top, got bottom = {}, top = {}", name, p[2], p[3]));
    w.position = p;
  }
}

void read_preparation(TableReader& r, PreparationSettings& p) {
  r.number("deposition_time", p.deposition_time, gt(0));
  r.number("ramp_time", p.ramp_time, gt(0));
  r.number("max_time", p.max_time, gt(0));
  r.number("kinetic_threshold", p.kinetic_threshold, gt(0));
}

void read_loading(TableReader& r, LoadingSettings& l) {
  r.number("p0", l.p0, gt(0));
  const toml::node* amp = r.find("amplitude");
  if (amp) l.amplitude = r.ctx().number(*amp, r.name("amplitude"), ge(0));
  r.number("period", l.period, gt(0));
  r.integer("cycles", l.cycles, 0);
  r.choice("mode", l.mode, kLoadingModes);
  r.number("perturbation", l.perturbation, ge(0));
  r.integer("perturbation_seed", l.perturbation_seed);
  if (l.mode == "decrease" && l.amplitude > 1.0)
    r.ctx().fail(amp ? line_of(*amp) : r.line(),
                 fmt::format("{}: must be ≤ 1 when loading.mode = \"decrease\" (σ2 = p0 (1 − amplitude) "
                             "must stay ≥ 0), got {}",
                             r.name("amplitude"), l.amplitude));
}

void read_compare(TableReader& r, CompareSettings& c) {
  if (const toml::node* n = r.find("models")) {
    auto a = n->as_array();
    if (!a || a->empty())
      r.ctx().fail(*n, fmt::format("{}: expected a non-empty array of \"law/tangential\" strings", r.name("models")));
    c.models.clear();
    for (std::size_t k = 0; k < a->size(); ++k) {
      const toml::node& e = *a->get(k);
      auto s = e.as_string();
      const std::string item = fmt::format("{}[{}]", r.name("models"), k);
      if (!s) r.ctx().fail(e, fmt::format("{}: expected a string \"law/tangential\", got {}", item, type_name(e)));
      const std::string v = s->get();
      const auto slash = v.find('/');
      const std::string law = v.substr(0, slash);
      const std::string tangential = slash == std::string::npos ? "" : v.substr(slash + 1);
      if (slash == std::string::npos ||
          std::find(kContactLaws.begin(), kContactLaws.end(), law) == kContactLaws.end() ||
          std::find(kTangentialModels.begin(), kTangentialModels.end(), tangential) == kTangentialModels.end())
        r.ctx().fail(e, fmt::format("{}: \"{}\" is not \"law/tangential\" with law one of {} and tangential one of {}",
                                    item, v, quoted_list(kContactLaws), quoted_list(kTangentialModels)));
      c.models.push_back(v);
    }
  }
  r.number("radius", c.radius, gt(0));
}

void read_output(TableReader& r, OutputSettings& o) {
  r.string("dir", o.dir, /*non_empty=*/true);
  r.integer("every", o.every, 1);
  r.boolean("micro", o.micro);
  r.integer("micro_every", o.micro_every, 1);
  r.integer("micro_tracked", o.micro_tracked, 0, 10000);
  r.boolean("vtk", o.vtk);
  r.integer("checkpoint_every", o.checkpoint_every, 0);
  r.integer("checkpoint_keep", o.checkpoint_keep, 1);
}

// Reads [[name]] (a non-empty array of tables), calling read(reader) per entry.
template <class F>
void read_table_array(const Context& ctx, const toml::node& n, std::string_view name, F&& read) {
  auto a = n.as_array();
  if (!a) ctx.fail(n, fmt::format("{}: expected an array of tables ([[{}]]), got {}", name, name, type_name(n)));
  if (a->empty()) ctx.fail(n, fmt::format("{}: must contain at least one entry", name));
  for (std::size_t k = 0; k < a->size(); ++k) {
    const toml::node& e = *a->get(k);
    const std::string path = fmt::format("{}[{}]", name, k);
    auto t = e.as_table();
    if (!t) ctx.fail(e, fmt::format("{}: expected a table, got {}", path, type_name(e)));
    TableReader r(ctx, *t, path);
    read(r);
    r.finish();
  }
}

// ---------------------------------------------------------------------------
// Writing.

std::string fmt_double(double v) {
  std::string s = fmt::format("{}", v);
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string fmt_string(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\f': out += "\\f"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f)
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
        else
          out += ch;
    }
  }
  return out + "\"";
}

std::string fmt_vec2(const Vec2& v) { return fmt::format("[{}, {}]", fmt_double(v.x()), fmt_double(v.y())); }

void write_sample(std::string& o, const SampleSettings& s, std::string_view prefix) {
  o += fmt::format("{}cells_x = {}\n", prefix, s.cells_x);
  o += fmt::format("{}cells_y = {}\n", prefix, s.cells_y);
  o += fmt::format("{}cell_size = {}\n", prefix, fmt_double(s.cell_size));
  o += fmt::format("{}seed = {}\n", prefix, s.seed);
  o += fmt::format("{}radius = {}\n", prefix, fmt_double(s.radius));
  o += fmt::format("{}jitter = {}\n", prefix, fmt_double(s.jitter));
  o += fmt::format("{}spacing = {}\n", prefix, fmt_double(s.spacing));
}

}  // namespace

// ---------------------------------------------------------------------------

Scene parse_scene(const std::string& text, const std::string& source_name) {
  const Context ctx{source_name};
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw SceneError(fmt::format("{}:{}:{}: {}", source_name, e.source().begin.line, e.source().begin.column,
                                 e.description()));
  }

  Scene s;
  s.source = source_name;

  // Top level: named tables and arrays of tables only.
  struct Entry {
    std::string_view name;
    bool is_array;
  };
  static constexpr std::array kTop{
      Entry{"contact", false},     Entry{"integrator", false}, Entry{"material", false},
      Entry{"sample", false},      Entry{"particle", true},    Entry{"gravity", false},
      Entry{"walls", false},       Entry{"preparation", false}, Entry{"loading", false},
      Entry{"output", false},      Entry{"compare", false},    Entry{"contact_spring", true},
  };
  for (auto&& [k, v] : root) {
    // k named through a reference: Clang < 16 cannot capture a structured binding.
    const auto& key = k;
    auto it = std::find_if(kTop.begin(), kTop.end(), [&](const Entry& e) { return e.name == key.str(); });
    if (it != kTop.end()) continue;
    std::string expected;
    for (const Entry& e : kTop)
      expected += fmt::format("{}{}{}{}", expected.empty() ? "" : ", ", e.is_array ? "[[" : "[", e.name,
                              e.is_array ? "]]" : "]");
    ctx.fail(static_cast<int>(k.source().begin.line),
             fmt::format("unknown {} '{}' (expected one of: {})",
                         v.is_table() || v.is_array_of_tables() ? "table" : "key", k.str(), expected));
  }

  auto table = [&](std::string_view name, auto&& read) {
    if (const toml::node* n = root.get(name)) {
      auto t = n->as_table();
      if (!t) ctx.fail(*n, fmt::format("{}: expected a table ([{}]), got {}", name, name, type_name(*n)));
      TableReader r(ctx, *t, std::string(name));
      read(r);
      r.finish();
    }
  };

  table("contact", [&](TableReader& r) { read_contact(r, s.contact); });
  table("integrator", [&](TableReader& r) { read_integrator(r, s.integrator); });
  // Event restarts locate law B's vertex–edge events and rebuild a Gear history.
  if (s.integrator.event_restart && (s.integrator.scheme.rfind("gear", 0) != 0 || s.contact.law != "spheropolygon"))
    ctx.fail(s.integrator.event_restart_line,
             fmt::format("integrator.event_restart: needs scheme \"gear4\" or \"gear5\" and contact.law = "
                         "\"spheropolygon\", got scheme \"{}\" and law \"{}\"",
                         s.integrator.scheme, s.contact.law));
  table("material", [&](TableReader& r) { read_material(r, s.material); });
  table("sample", [&](TableReader& r) { read_sample(r, s.sample.emplace()); });
  if (const toml::node* n = root.get("particle")) {
    read_table_array(ctx, *n, "particle", [&](TableReader& r) { read_particle(r, s.particles.emplace_back()); });
    if (s.sample) {
      const int sample_line = line_of(*root.get("sample"));
      ctx.fail(std::max(sample_line, s.particles.front().line),
               fmt::format("both [sample] (line {}) and [[particle]] (line {}) given; use one or the other",
                           sample_line, s.particles.front().line));
    }
  }
  if (!s.sample && s.particles.empty()) s.sample = SampleSettings{};
  table("gravity", [&](TableReader& r) { read_gravity(r, s.gravity); });
  table("walls", [&](TableReader& r) { read_walls(r, s.walls); });
  table("preparation", [&](TableReader& r) { read_preparation(r, s.preparation); });
  table("loading", [&](TableReader& r) { read_loading(r, s.loading); });
  table("output", [&](TableReader& r) { read_output(r, s.output); });
  table("compare", [&](TableReader& r) { read_compare(r, s.compare); });
  if (const toml::node* n = root.get("contact_spring")) {
    const auto n_particles = static_cast<std::int64_t>(s.particles.size());
    read_table_array(ctx, *n, "contact_spring", [&](TableReader& r) {
      ContactSpec& c = s.contacts.emplace_back();
      const toml::node& in = r.require("i");
      const toml::node& jn = r.require("j");
      c.i = static_cast<int>(ctx.integer(in, r.name("i"), 0, kIntMax));
      c.j = static_cast<int>(ctx.integer(jn, r.name("j"), kIntMin, kIntMax));
      if (!(c.j > c.i || (c.j < 0 && c.j >= -kWallCount)))
        ctx.fail(jn, fmt::format("{}: must be > i (= {}) for a particle, or in [{}, -1] for a wall (j = -1 - w), "
                                 "got {}",
                                 r.name("j"), c.i, -kWallCount, c.j));
      if (n_particles > 0) {
        if (c.i >= n_particles)
          ctx.fail(in, fmt::format("{}: no particle {} (the scene has {} particle(s), numbered from 0)", r.name("i"), c.i,
                                   n_particles));
        if (c.j >= n_particles)
          ctx.fail(jn, fmt::format("{}: no particle {} (the scene has {} particle(s), numbered from 0)", r.name("j"), c.j,
                                   n_particles));
      }
      r.integer("feature", c.feature, 0);
      r.number("xi", c.xi, any());
      r.vec2("anchor_i", c.anchor_i);
      r.vec2("anchor_j", c.anchor_j);
    });
  }
  return s;
}

Scene load_scene(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(fmt::format("{}: cannot open file", path));
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw SceneError(fmt::format("{}: cannot read file", path));
  Scene s = parse_scene(buf.str(), path);
  s.source = path;
  return s;
}

std::string write_scene(const Scene& s) { return write_scene(s, ""); }

std::string write_scene(const Scene& s, const std::string& extra_comment) {
  std::string o = "# sprat scene (resolved)\n";
  if (!extra_comment.empty()) {
    std::istringstream lines(extra_comment);
    for (std::string line; std::getline(lines, line);) o += line.empty() ? "#\n" : "# " + line + "\n";
  }
  std::string source = s.source;
  std::replace_if(source.begin(), source.end(), [](char ch) { return ch == '\n' || ch == '\r'; }, ' ');
  o += fmt::format("# source: {}\n", source);

  const ContactSettings& c = s.contact;
  o += "\n[contact]\n";
  o += fmt::format("law = {}\n", fmt_string(c.law));
  o += fmt::format("tangential = {}\n", fmt_string(c.tangential));
  o += fmt::format("k_n = {}\n", fmt_double(c.k_n));
  o += fmt::format("k_t = {}\n", fmt_double(c.k_t));
  o += fmt::format("mu = {}\n", fmt_double(c.mu));
  o += fmt::format("gamma_n = {}\n", fmt_double(c.gamma_n));
  o += fmt::format("gamma_t = {}\n", fmt_double(c.gamma_t));
  o += fmt::format("lc_factor = {}\n", fmt_double(c.lc_factor));

  const IntegratorSettings& in = s.integrator;
  o += "\n[integrator]\n";
  o += fmt::format("scheme = {}\n", fmt_string(in.scheme));
  o += fmt::format("dt = {}\n", fmt_double(in.dt));
  if (in.dt_factor)
    o += fmt::format("dt_factor = {}\n", fmt_double(*in.dt_factor));
  else
    o += "# dt_factor: unset, the fixed dt is used\n";
  o += fmt::format("rtol = {}\n", fmt_double(in.rtol));
  o += fmt::format("atol = {}\n", fmt_double(in.atol));
  if (in.event_restart) o += "event_restart = true\n";  // written only when on: default scenes read as before

  o += "\n[material]\n";
  o += fmt::format("density = {}\n", fmt_double(s.material.density));

  if (s.particles.empty()) {
    o += "\n[sample]\n";
    write_sample(o, s.sample.value_or(SampleSettings{}), "");
  } else if (s.sample) {
    // A scene holding both (e.g. a generated sample): the particles are the
    // input; the generator settings are kept as a comment.
    o += "\n# The particles below were generated from:\n# [sample]\n";
    write_sample(o, *s.sample, "# ");
  }

  o += "\n[gravity]\n";
  o += fmt::format("enabled = {}\n", s.gravity.enabled);
  o += fmt::format("g = {}\n", fmt_vec2(s.gravity.g));

  const WallSettings& w = s.walls;
  o += "\n[walls]\n";
  o += fmt::format("enabled = {}\n", w.enabled);
  o += fmt::format("gamma_b = {}\n", fmt_double(w.gamma_b));
  o += fmt::format("mass_factor = {}\n", fmt_double(w.mass_factor));
  o += fmt::format("mu = {}\n", fmt_double(w.mu));
  if (w.position) {
    const auto& p = *w.position;
    o += fmt::format("position = [{}, {}, {}, {}]  # left, right, bottom, top\n", fmt_double(p[0]),
                     fmt_double(p[1]), fmt_double(p[2]), fmt_double(p[3]));
  } else {
    o += "# position: unset, the walls are placed around the sample\n";
  }

  const PreparationSettings& p = s.preparation;
  o += "\n[preparation]\n";
  o += fmt::format("deposition_time = {}\n", fmt_double(p.deposition_time));
  o += fmt::format("ramp_time = {}\n", fmt_double(p.ramp_time));
  o += fmt::format("max_time = {}\n", fmt_double(p.max_time));
  o += fmt::format("kinetic_threshold = {}\n", fmt_double(p.kinetic_threshold));

  const LoadingSettings& l = s.loading;
  o += "\n[loading]\n";
  o += fmt::format("p0 = {}\n", fmt_double(l.p0));
  o += fmt::format("amplitude = {}\n", fmt_double(l.amplitude));
  o += fmt::format("period = {}\n", fmt_double(l.period));
  o += fmt::format("cycles = {}\n", l.cycles);
  o += fmt::format("mode = {}\n", fmt_string(l.mode));
  o += fmt::format("perturbation = {}\n", fmt_double(l.perturbation));
  o += fmt::format("perturbation_seed = {}\n", l.perturbation_seed);

  o += "\n[output]\n";
  o += fmt::format("dir = {}\n", fmt_string(s.output.dir));
  o += fmt::format("every = {}\n", s.output.every);
  o += fmt::format("micro = {}\n", s.output.micro);
  o += fmt::format("micro_every = {}\n", s.output.micro_every);
  o += fmt::format("micro_tracked = {}\n", s.output.micro_tracked);
  o += fmt::format("vtk = {}\n", s.output.vtk);
  o += fmt::format("checkpoint_every = {}\n", s.output.checkpoint_every);
  o += fmt::format("checkpoint_keep = {}\n", s.output.checkpoint_keep);

  o += "\n[compare]\nmodels = [";
  for (std::size_t k = 0; k < s.compare.models.size(); ++k) o += (k ? ", " : "") + fmt_string(s.compare.models[k]);
  o += "]\n";
  o += fmt::format("radius = {}\n", fmt_double(s.compare.radius));

  for (const ParticleSpec& q : s.particles) {
    o += "\n[[particle]]\nvertices = [";
    for (std::size_t k = 0; k < q.vertices.size(); ++k) o += (k ? ", " : "") + fmt_vec2(q.vertices[k]);
    o += "]\n";
    o += fmt::format("radius = {}\n", fmt_double(q.radius));
    o += fmt::format("velocity = {}\n", fmt_vec2(q.velocity));
    o += fmt::format("angular_velocity = {}\n", fmt_double(q.angular_velocity));
  }

  for (const ContactSpec& cs : s.contacts)
    o += fmt::format("\n[[contact_spring]]\ni = {}\nj = {}\nfeature = {}\nxi = {}\nanchor_i = {}\nanchor_j = {}\n", cs.i,
                     cs.j, cs.feature, fmt_double(cs.xi), fmt_vec2(cs.anchor_i), fmt_vec2(cs.anchor_j));
  return o;
}

}  // namespace sprat
