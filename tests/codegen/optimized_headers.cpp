// Every generated header of the codegen tests, compiled at -O3 (tests/CMakeLists.txt): the
// optimizer's flow analysis raises warnings that -O2 does not (GCC 12's -Wrestrict once did in
// add_sensor), and users build their agents optimized with warnings as errors.
#include "codegen_constructs.hpp"
#include "codegen_families.hpp"
#include "codegen_fruit.hpp"
#include "codegen_grid.hpp"
#include "codegen_gridworld.hpp"
#include "codegen_gridworld_all.hpp"
#include "codegen_language.hpp"
#include "codegen_names.hpp"
#include "codegen_ranges.hpp"
#include "codegen_sid.hpp"
#include "codegen_sid_coupled.hpp"
#include "codegen_taxi.hpp"
#include "codegen_transition.hpp"

// The layouts instantiate add_sensor, the agents the runtime's hot path.
int main() {
  auto grid = gen_grid::make_agent(gen_grid::Task::layout());
  auto sid = gen_sid::make_agent(gen_sid::Task::layout());
  auto fruit = gen_fruit::make_agent(gen_fruit::Task::layout());
  auto lang = language::make_agent(language::Task::layout());
  auto weighted = families::make_agent(families::Task::layout());
  auto cells = ::grid::make_agent(::grid::Task::layout());
  auto moves = transition::make_agent(transition::Task::layout());
  auto taxi = gen_taxi::make_agent(gen_taxi::Task::layout());
  return int(grid.steps() + sid.steps() + fruit.steps() + lang.steps() + weighted.steps() +
             cells.steps() + moves.steps() + taxi.steps());
}
