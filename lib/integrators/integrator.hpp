#pragma once
// The integrator interface shared by every time-stepping scheme.
//
// A scheme is one file (a method type) with
//   using History = ...;                       per-block state (e.g. stored derivatives)
//   static std::optional<M> from_scheme(std::string_view scene_name, double dt);
//   double dt() const;
//   void predict(std::span<double> x, std::span<double> v, History&) const;
//   void correct(std::span<double> x, std::span<double> v, std::span<const double> a, History&) const;
//   void start(std::span<const double> a, History&) const;   // resizes the history
// and History::resize(n), History::size(), History::clear(i) (forget the motion
// of entry i: a held degree of freedom). All schemes share one force routine:
// predict → forces at the predicted state → correct.
//
// An adaptive scheme (CVODE) has no predict/correct: it integrates the
// world's right-hand side over one event interval of length dt() (see
// integrators/cvode.hpp; the world calls adaptive()). Its from_scheme takes
// (scheme, dt, rtol, atol).
//
// Integrator holds the scheme chosen once from the scene, together with one
// history per block of degrees of freedom, in a std::variant: one visit per
// block per call, never a virtual call per degree of freedom.
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

#include "integrators/cvode.hpp"
#include "io/checkpoint.hpp"
#include "integrators/gear.hpp"
#include "integrators/range.hpp"
#include "integrators/verlet.hpp"

namespace sprat {

// Registration: one line per scheme (method type). The scene's names are
// matched by each method's from_scheme, in this order.
using IntegratorMethods = std::variant<GearPredictorCorrector, VelocityVerlet, CvodeIntegrator>;

// The blocks of degrees of freedom the world integrates, each with its history.
enum class Block : int { translation = 0, rotation = 1, walls = 2 };
inline constexpr std::size_t kBlockCount = 3;

template <class Method>
struct SchemeState {
  Method method;
  std::array<typename Method::History, kBlockCount> history{};
};

namespace detail {
template <class M, class V>
struct IsMethod : std::false_type {};
template <class M, class... Ms>
struct IsMethod<M, std::variant<Ms...>> : std::bool_constant<(std::is_same_v<M, Ms> || ...)> {};

template <class V>
struct SchemeStates;
template <class... M>
struct SchemeStates<std::variant<M...>> {
  using type = std::variant<SchemeState<M>...>;
};
}  // namespace detail

class Integrator {
 public:
  using State = typename detail::SchemeStates<IntegratorMethods>::type;

  template <class Method>
    requires detail::IsMethod<Method, IntegratorMethods>::value
  explicit Integrator(Method m) : dt_(m.dt()), state_(SchemeState<Method>{std::move(m), {}}) {}

  // The method registered under the scene's [integrator] scheme name;
  // std::invalid_argument if none is.
  // rtol, atol: tolerances of the adaptive schemes (ignored by the others).
  static Integrator from_scheme(std::string_view scheme, double dt, double rtol = 1e-8, double atol = 1e-12) {
    std::optional<Integrator> found;
    auto try_one = [&]<class M>(std::type_identity<M>) {
      if (found) return;
      std::optional<M> m;
      if constexpr (kAdaptive<M>) {
        m = M::from_scheme(scheme, dt, rtol, atol);
      } else {
        m = M::from_scheme(scheme, dt);
      }
      if (m) found.emplace(std::move(*m));
    };
    [&]<class... M>(std::type_identity<std::variant<M...>>) {
      (try_one(std::type_identity<M>{}), ...);
    }(std::type_identity<IntegratorMethods>{});
    if (!found) throw std::invalid_argument("unknown integrator scheme \"" + std::string(scheme) + "\"");
    return std::move(*found);
  }

  double dt() const { return dt_; }

  void resize(Block b, std::size_t n) {
    std::visit([&](auto& s) { s.history[index(b)].resize(n); }, state_);
  }
  std::size_t size(Block b) const {
    return std::visit([&](const auto& s) { return s.history[index(b)].size(); }, state_);
  }
  // The fixed-step interface; no-ops for an adaptive scheme.
  void start(Block b, std::span<const double> a) {
    std::visit([&]<class S>(S& s) {
      if constexpr (!kAdaptive<decltype(s.method)>) s.method.start(a, s.history[index(b)]);
    }, state_);
  }
  // Restart from known derivatives a, a', a'', a''' (event restarts): the
  // schemes that store higher derivatives take them all, the others a.
  void restart(Block b, std::span<const double> a, std::span<const double> jerk, std::span<const double> snap,
               std::span<const double> crackle) {
    std::visit([&]<class S>(S& s) {
      auto& h = s.history[index(b)];
      if constexpr (requires { s.method.restart(a, jerk, snap, crackle, h); })
        s.method.restart(a, jerk, snap, crackle, h);
      else if constexpr (!kAdaptive<decltype(s.method)>)
        s.method.start(a, h);
    }, state_);
  }
  // x, v (and a) are the whole block; only the entries in r are advanced.
  void predict(Block b, std::span<double> x, std::span<double> v, Range r = {}) {
    std::visit([&]<class S>(S& s) {
      if constexpr (!kAdaptive<decltype(s.method)>) s.method.predict(x, v, s.history[index(b)], r);
    }, state_);
  }
  void correct(Block b, std::span<double> x, std::span<double> v, std::span<const double> a, Range r = {}) {
    std::visit([&]<class S>(S& s) {
      if constexpr (!kAdaptive<decltype(s.method)>) s.method.correct(x, v, a, s.history[index(b)], r);
    }, state_);
  }
  // The adaptive solver in use, or nullptr for a fixed-step scheme.
  CvodeIntegrator* adaptive() {
    auto* s = std::get_if<SchemeState<CvodeIntegrator>>(&state_);
    return s ? &s->method : nullptr;
  }
  const CvodeIntegrator* adaptive() const {
    const auto* s = std::get_if<SchemeState<CvodeIntegrator>>(&state_);
    return s ? &s->method : nullptr;
  }
  // Forgets the motion stored for entry i of block b (a held degree of freedom).
  void clear(Block b, std::size_t i) {
    std::visit([&](auto& s) { s.history[index(b)].clear(i); }, state_);
  }

  // Checkpoints: the scheme (which must be the same on restore), Δt and the
  // history of every block.
  void save(CheckpointWriter& out) const {
    out.section("INTG");
    out.put<std::uint64_t>(state_.index());
    out.put(dt_);
    std::visit([&](const auto& s) {
      for (const auto& h : s.history) h.save(out);
    }, state_);
  }
  void restore(CheckpointReader& in) {
    in.section("INTG");
    if (in.get<std::uint64_t>() != state_.index() || in.get<double>() != dt_)
      in.fail("it was written with another integrator scheme or time step than the run's scene");
    std::visit([&](auto& s) {
      for (auto& h : s.history) h.restore(in);
    }, state_);
  }

  // The method in use, e.g. holds<VelocityVerlet>().
  template <class Method>
  bool holds() const {
    return std::holds_alternative<SchemeState<Method>>(state_);
  }
  const State& state() const { return state_; }

 private:
  template <class M>
  static constexpr bool kAdaptive = std::is_same_v<M, CvodeIntegrator>;
  static std::size_t index(Block b) { return static_cast<std::size_t>(b); }

  double dt_;
  State state_;
};

}  // namespace sprat
