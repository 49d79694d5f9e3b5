#include "driver/output_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <system_error>

#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include "driver/spec_input.hpp"
#include "rewardc/atomic_file.hpp"

namespace rewardc::driver {

namespace {

namespace fs = std::filesystem;

bool report_failure(const char* what, const std::string& path) {
  std::cerr << fmt::format("rewardc: error: cannot {} '{}': {}\n", what, path,
                           std::strerror(errno));
  return false;
}

// Whether two paths name one file, through any path, symlink or hard link, or would once the
// dangling links among them are created.
bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  if (fs::equivalent(a, b, error)) {
    return true;
  }
  const std::optional<std::string> a_target = resolve_links(a);
  const std::optional<std::string> b_target = resolve_links(b);
  return a_target && b_target &&
         fs::weakly_canonical(*a_target, error) == fs::weakly_canonical(*b_target, error);
}

}  // namespace

void check_output_is_not_input(const std::string& output, const std::vector<std::string>& inputs,
                               std::string_view option) {
  if (output.empty() || output == "-") {
    return;
  }
  for (const std::string& input : inputs) {
    if (input.empty() || input == "-") {
      continue;
    }
    if (same_file(output, input)) {
      throw UsageError{fmt::format(
          "{} '{}' is the input '{}': writing it would destroy what this command reads; name "
          "another file",
          option, output, input)};
    }
  }
}

bool write_output(const std::string& shown, const std::string& text) {
  if (shown.empty() || shown == "-") {
    std::cout << text << std::flush;
    return true;
  }
  // The kernel follows the links first: /dev/stdout names a pipe through /proc's links,
  // which have no path of their own to rename over.
  struct stat st {};
  if (stat(shown.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      errno = EISDIR;
      return report_failure("write", shown);
    }
    // `-o /dev/stdout` is our own stdout, which reopening need not be allowed to reach (a
    // pipe another user made): write to the descriptor we have.
    struct stat out {};
    if (fstat(STDOUT_FILENO, &out) == 0 && out.st_dev == st.st_dev && out.st_ino == st.st_ino &&
        !S_ISREG(st.st_mode)) {
      std::cout << text << std::flush;
      return static_cast<bool>(std::cout) || report_failure("write", shown);
    }
  }
  try {
    write_file_atomically(shown, text);
  } catch (const AtomicFileError& e) {
    std::cerr << fmt::format("rewardc: error: {}\n", e.what());
    return false;
  }
  return true;
}

std::optional<std::string> write_refusal(const std::string& path) {
  const std::string directory = atomic_file_detail::directory_of(path);
  if (access(directory.c_str(), W_OK) != 0) {
    return fmt::format("cannot write in '{}': {}", directory, std::strerror(errno));
  }
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    return S_ISDIR(st.st_mode) ? std::optional<std::string>("it is a directory") : std::nullopt;
  }
  if ((st.st_mode & 0222) == 0) {
    return fmt::format(
        "it is write-protected (mode {:04o}); make it writable or name another "
        "file",
        st.st_mode & 07777);
  }
  if (access(path.c_str(), W_OK) != 0) {
    return fmt::format("cannot write it: {}", std::strerror(errno));
  }
  return std::nullopt;
}

void check_outputs_differ(const std::string& first, std::string_view first_option,
                          const std::string& second, std::string_view second_option) {
  if (first.empty() || second.empty() || first == "-" || second == "-") {
    return;
  }
  if (same_file(first, second)) {
    throw UsageError{
        fmt::format("{} '{}' and {} '{}' are one file: the second write would "
                    "replace the first; name two files",
                    first_option, first, second_option, second)};
  }
}

}  // namespace rewardc::driver
