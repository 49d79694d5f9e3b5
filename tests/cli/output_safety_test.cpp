// Outputs that must never destroy data: --save and -o refuse the spec and each other, keep an
// existing file's mode, refuse a write-protected one, and Ctrl-C during a run saves what was
// learned and says so.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/support/files.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::CommandResult;
using rewardc::testing::read_file;
using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;
using rewardc::testing::TempDir;

namespace {

namespace fs = std::filesystem;

// A copy of the grid world's spec that a test may try to destroy.
std::string victim_spec(const TempDir& dir) {
  const std::string spec = dir.file("victim.rwd");
  fs::copy_file(source_path("examples/gridworld.rwd"), spec);
  return spec;
}

std::vector<std::string> short_run(const std::string& spec) {
  return {"run", spec, "--env", "gridworld", "--steps", "100", "--eval-episodes", "1"};
}

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

unsigned mode_of(const std::string& path) {
  struct stat st {};
  REQUIRE(::stat(path.c_str(), &st) == 0);
  return st.st_mode & 07777;
}

}  // namespace

TEST_CASE("run --save refuses the spec, by path, symlink or hard link, and -o's file") {
  TempDir dir;
  const std::string spec = victim_spec(dir);
  const std::string text = read_file(spec);
  fs::create_symlink(spec, dir.file("link.rwd"));
  fs::create_hard_link(spec, dir.file("hard.rwd"));
  for (const std::string& target : {spec, dir.file("link.rwd"), dir.file("hard.rwd")}) {
    CommandResult r = run_rewardc(with(short_run(spec), {"--save", target}));
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("--save '" + target + "' is the input '" + spec + "'"));
    CHECK(read_file(spec) == text);
  }
  // The summary would land on the checkpoint.
  const std::string out = dir.file("out");
  CommandResult both = run_rewardc(with(short_run(spec), {"--save", out, "-o", out}));
  CHECK(both.exit_code == 2);
  CHECK_THAT(both.err, Catch::Contains("--save '" + out + "' and -o '" + out + "' are one file"));
  CHECK_FALSE(fs::exists(out));
  // A checkpoint is binary: no file named '-', no bytes on stdout.
  CommandResult dash = run_rewardc(with(short_run(spec), {"--save", "-"}));
  CHECK(dash.exit_code == 2);
  CHECK_THAT(dash.err, Catch::Contains("--save -: a checkpoint is binary"));
  CHECK(dash.out.empty());
  CHECK_FALSE(fs::exists("-"));
  // Continuing a checkpoint into itself is allowed: it is read before it is replaced.
  const std::string ckpt = dir.file("grid.ckpt");
  REQUIRE(run_rewardc(with(short_run(spec), {"--save", ckpt})).exit_code == 0);
  CommandResult again = run_rewardc(with(short_run(spec), {"--load", ckpt, "--save", ckpt}));
  INFO(again.err);
  CHECK(again.exit_code == 0);
  CHECK_THAT(again.out, Catch::Contains("agent total 200"));
}

TEST_CASE(
    "outputs of -o and --save keep an existing file's mode and refuse a write-protected one") {
  TempDir dir;
  const std::string spec = victim_spec(dir);
  const std::string out = dir.file("summary.txt");
  const std::string ckpt = dir.file("grid.ckpt");
  std::ofstream(out) << "old summary\n";
  std::ofstream(ckpt) << "old checkpoint\n";
  fs::permissions(out, fs::perms(0755));
  fs::permissions(ckpt, fs::perms(0600));
  CommandResult r = run_rewardc(with(short_run(spec), {"-o", out, "--save", ckpt}));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(mode_of(out) == 0755);
  CHECK(mode_of(ckpt) == 0600);
  CHECK_THAT(read_file(out), Catch::Contains("training"));
  CommandResult compiled = run_rewardc({"compile", spec, "-o", out});
  REQUIRE(compiled.exit_code == 0);
  CHECK(mode_of(out) == 0755);

  // Write-protected: refused before training (run), or at the write (compile), the file whole.
  fs::permissions(out, fs::perms(0444));
  fs::permissions(ckpt, fs::perms(0444));
  const std::string kept_out = read_file(out);
  const std::string kept_ckpt = read_file(ckpt);
  CommandResult run_o = run_rewardc(with(short_run(spec), {"-o", out}));
  CHECK(run_o.exit_code == 1);
  CHECK_THAT(run_o.err, Catch::Contains("-o " + out + ": it is write-protected (mode 0444)"));
  CommandResult run_save = run_rewardc(with(short_run(spec), {"--save", ckpt}));
  CHECK(run_save.exit_code == 1);
  CHECK_THAT(run_save.err, Catch::Contains("--save " + ckpt + ": it is write-protected"));
  CommandResult compile_o = run_rewardc({"compile", spec, "-o", out});
  CHECK(compile_o.exit_code == 1);
  CHECK_THAT(compile_o.err,
             Catch::Contains("cannot write '" + out + "': it is write-protected (mode 0444)"));
  CHECK(read_file(out) == kept_out);
  CHECK(read_file(ckpt) == kept_ckpt);
  CHECK(mode_of(out) == 0444);
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir.path)) {
    left.push_back(entry.path().filename().string());
  }
  std::sort(left.begin(), left.end());
  CHECK(left == std::vector<std::string>{"grid.ckpt", "summary.txt", "victim.rwd"});
}

TEST_CASE("Ctrl-C during run: stops between steps, saves the checkpoint, prints the summary") {
  TempDir dir;
  const std::string spec = victim_spec(dir);
  const std::string ckpt = dir.file("grid.ckpt");
  // A billion steps: far more than a second of training, so the signal arrives while it trains.
  CommandResult r = run_rewardc({"run", spec, "--env", "gridworld", "--steps", "1000000000",
                                 "--save", ckpt, "--format", "json"},
                                "", 1500);
  INFO(r.err);
  CHECK(r.exit_code == 130);
  CHECK_THAT(r.err, Catch::Contains("rewardc: interrupted at step ") &&
                        Catch::Contains("of 1000000000; checkpoint '" + ckpt + "' saved"));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto trained = j["training"]["steps"].get<std::int64_t>();
  CHECK(trained > 0);
  CHECK(trained < 1000000000);
  CHECK(j["training"]["interrupted"] == 1000000000);
  CHECK(j["training"]["agent_steps"] == trained);
  CHECK(j["evaluation"].contains("before"));
  CHECK_FALSE(j["evaluation"].contains("after"));
  CHECK(j["saved"] == ckpt);
  // The checkpoint holds what was trained, and loads.
  CommandResult loaded = run_rewardc({"run", spec, "--env", "gridworld", "--steps", "10", "--load",
                                      ckpt, "--format", "json", "--eval-episodes", "0"});
  INFO(loaded.err);
  REQUIRE(loaded.exit_code == 0);
  CHECK(nlohmann::json::parse(loaded.out)["training"]["agent_steps_before"] == trained);

  // The text summary says it too; without --save, that nothing was saved.
  CommandResult text =
      run_rewardc({"run", spec, "--env", "gridworld", "--steps", "1000000000"}, "", 1500);
  CHECK(text.exit_code == 130);
  CHECK_THAT(text.err, Catch::Contains("nothing saved (no --save)"));
  CHECK_THAT(text.out, Catch::Contains("interrupted (Ctrl-C) of 1000000000 steps asked for") &&
                           Catch::Contains("not evaluated: the run was interrupted"));
}
