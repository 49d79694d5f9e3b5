// The environment API (Gymnasium-like) that agents and experiments are written against, and a
// type-erased wrapper for the command line, which picks an environment by name at run time.
#pragma once

#include <concepts>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include <rewardc/observation_layout.hpp>

namespace rewardc {

// What one step returns. The observation is a view of the environment's own buffer: it is
// valid until the next call to reset or step, so an experiment loop copies nothing.
struct StepResult {
  std::span<const std::int32_t> observation;
  double reward = 0;
  bool terminated = false;  // the task's episode is over (all goals reached, ...)
  bool truncated = false;   // the step cap ended the episode first
};

// An environment is a concrete class (the experiment loop makes no virtual call):
// - reset(seed) starts an episode; everything random in it is drawn from the environment's
//   own Rng seeded with `seed`, so the same seed and the same actions give the same episode;
// - step(action) applies an action ordinal in 0 .. action_count()-1; stepping an episode
//   that ended, or before the first reset, throws std::logic_error, and an action out of
//   range throws std::out_of_range;
// - layout() names the observation's slots exactly as the matching spec does;
// - action_names() lists the actions in the spec's declaration order.
template <class E>
concept Environment = requires(E& env, const E& cenv, std::uint64_t seed, int action) {
  { env.reset(seed) } -> std::same_as<std::span<const std::int32_t>>;
  { env.step(action) } -> std::same_as<StepResult>;
  { cenv.observation() } -> std::same_as<std::span<const std::int32_t>>;
  { cenv.layout() } -> std::same_as<const ObservationLayout&>;
  { cenv.action_count() } -> std::same_as<int>;
  { cenv.action_names() } -> std::same_as<std::span<const std::string_view>>;
};

// Helpers for building layouts slot by slot, in the spec's naming.
inline SensorLayout bool_slot(std::string name) {
  return {std::move(name), 2, 0};
}
inline SensorLayout range_slot(std::string name, std::int32_t low, std::int32_t high) {
  return {std::move(name), std::int64_t{high} - std::int64_t{low} + 1, low};
}
inline SensorLayout enum_slot(std::string name, std::int32_t members) {
  return {std::move(name), members, 0};
}
inline std::string element_name(std::string_view sensor, std::int32_t index) {
  return std::string(sensor) + "[" + std::to_string(index) + "]";
}

// What a built-in world checks before each step: an episode is going on (`started` by a
// reset, not `over`), and the action is one of its own. `world` names it in the message.
void check_step(std::string_view world, bool started, bool over, int action, int action_count);

// Any Environment behind one virtual interface, for the command line (`rewardc run --env`).
// It costs a virtual call per step and is meant for exactly that use; experiments that care
// about speed use the concrete classes.
class AnyEnvironment {
 public:
  template <Environment E>
  explicit AnyEnvironment(E env) : impl_(std::make_unique<Model<E>>(std::move(env))) {}

  std::span<const std::int32_t> reset(std::uint64_t seed) { return impl_->reset(seed); }
  StepResult step(int action) { return impl_->step(action); }
  std::span<const std::int32_t> observation() const { return impl_->observation(); }
  const ObservationLayout& layout() const { return impl_->layout(); }
  int action_count() const { return impl_->action_count(); }
  std::span<const std::string_view> action_names() const { return impl_->action_names(); }
  // The environment's text view (its render(): every built-in world has one), or an empty
  // string for an environment without one.
  std::string render() const { return impl_->render(); }

 private:
  struct Interface {
    virtual ~Interface() = default;
    virtual std::span<const std::int32_t> reset(std::uint64_t seed) = 0;
    virtual StepResult step(int action) = 0;
    virtual std::span<const std::int32_t> observation() const = 0;
    virtual const ObservationLayout& layout() const = 0;
    virtual int action_count() const = 0;
    virtual std::span<const std::string_view> action_names() const = 0;
    virtual std::string render() const = 0;
  };

  template <class E>
  struct Model final : Interface {
    explicit Model(E e) : env(std::move(e)) {}
    std::span<const std::int32_t> reset(std::uint64_t seed) override { return env.reset(seed); }
    StepResult step(int action) override { return env.step(action); }
    std::span<const std::int32_t> observation() const override { return env.observation(); }
    const ObservationLayout& layout() const override { return env.layout(); }
    int action_count() const override { return env.action_count(); }
    std::span<const std::string_view> action_names() const override { return env.action_names(); }
    std::string render() const override {
      if constexpr (requires(const E& e) {
                      { e.render() } -> std::convertible_to<std::string>;
                    }) {
        return env.render();
      } else {
        return {};
      }
    }
    E env;
  };

  std::unique_ptr<Interface> impl_;
};

}  // namespace rewardc
