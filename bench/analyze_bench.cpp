// Analysis time of the grid world with N = 10, 1,000 and 100,000 goals (the analyzer's goal: the
// 100,000-goal spec in under 2 s on one core): front end, decomposition and text report.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "analyzer/report/report.hpp"
#include "bench/spec_analysis.hpp"

namespace {

using namespace rewardc;

std::vector<analyzer::ConstOverride> goals(benchmark::State& state) {
  return {{"N", double(state.range(0))}};
}

const std::string& gridworld_text() {
  static const std::string text = bench::read_text(bench::example_path("gridworld_latched.rwd"));
  return text;
}

// The work of `rewardc analyze -D N=...` up to the report: parse, resolve, decompose (with
// its verification). The file is read once, outside the measurement.
void BM_front_end_and_decompose(benchmark::State& state) {
  const grammar::SourceFile source("gridworld_latched.rwd", gridworld_text());
  const std::vector<analyzer::ConstOverride> overrides = goals(state);
  std::size_t modules = 0;
  for (auto _ : state) {
    analyzer::Model model = bench::front_end(source, overrides);
    analyzer::Decomposition decomposition = bench::decompose(source, model);
    modules = decomposition.modules.size();
    benchmark::DoNotOptimize(decomposition.modules.data());
  }
  state.counters["modules"] = double(modules);
}

// The front end alone, to tell its share from the decomposition's.
void BM_front_end(benchmark::State& state) {
  const grammar::SourceFile source("gridworld_latched.rwd", gridworld_text());
  const std::vector<analyzer::ConstOverride> overrides = goals(state);
  for (auto _ : state) {
    analyzer::Model model = bench::front_end(source, overrides);
    benchmark::DoNotOptimize(model.slots.data());
  }
}

// The text report of an analysis made once beforehand. Its length is reported too: one
// family, so it must not grow with N.
void BM_report_text(benchmark::State& state) {
  const bench::SpecAnalysis analysis =
      bench::analyze_example("gridworld_latched.rwd", goals(state));
  std::string text;
  for (auto _ : state) {
    text = analyzer::report_text(analysis.model, analysis.decomposition, analysis.source);
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["report_lines"] = double(std::count(text.begin(), text.end(), '\n'));
  state.counters["report_bytes"] = double(text.size());
}

// Few iterations for the large spec: one analysis takes long enough to time on its own.
BENCHMARK(BM_front_end_and_decompose)->Unit(benchmark::kMillisecond)->Arg(10)->Arg(1000);
BENCHMARK(BM_front_end_and_decompose)->Unit(benchmark::kMillisecond)->Arg(100'000)->Iterations(3);
BENCHMARK(BM_front_end)->Unit(benchmark::kMillisecond)->Arg(10)->Arg(1000);
BENCHMARK(BM_front_end)->Unit(benchmark::kMillisecond)->Arg(100'000)->Iterations(3);
BENCHMARK(BM_report_text)->Unit(benchmark::kMillisecond)->Arg(10)->Arg(1000);
BENCHMARK(BM_report_text)->Unit(benchmark::kMillisecond)->Arg(100'000)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
