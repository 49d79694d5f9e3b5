// Showing a long run's progress on a terminal without ever mixing it into redirected output:
// one updating line on stderr, erased when the run ends.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <iostream>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "driver/run_training.hpp"

namespace rewardc::driver::run_detail {

// The single updating line on a terminal; silent when stderr is not one.
class Progress {
 public:
  // `label` begins the line: the command (`rewardc run`) or the function that trains.
  explicit Progress(bool enabled, std::string label = "rewardc run")
      : enabled_(enabled && ::isatty(STDERR_FILENO) == 1), label_(std::move(label)) {}
  ~Progress() { finish(); }

  void update(std::int64_t step, std::int64_t steps, const EpisodeLog& log) {
    if (!enabled_ || (step & 1023) != 0) {
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (shown_ && now - last_ < std::chrono::milliseconds(100)) {
      return;
    }
    last_ = now;
    shown_ = true;
    // The environment's return beside the spec's: on a latched reward the spec's can fall as
    // the policy improves, while the environment's rises.
    std::cerr << fmt::format(
                     "\r{}: step {}/{} ({}%), {} episodes, recent return {:.3f}, recent spec "
                     "return {:.3f}\033[K",
                     label_, step, steps, step * 100 / steps, log.size(),
                     log.mean_recent_environment_return(100), log.mean_recent_return(100))
              << std::flush;
  }
  void finish() {
    if (shown_) {
      std::cerr << "\r\033[K" << std::flush;
      shown_ = false;
    }
  }

 private:
  bool enabled_;
  std::string label_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace rewardc::driver::run_detail
