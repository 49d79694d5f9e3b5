#include "driver/output_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include "driver/spec_input.hpp"

namespace rewardc::driver {

namespace {

namespace fs = std::filesystem;

// The file a path finally names: symlinks followed (relative targets against the link's own
// folder), even when the last one dangles, since then its target is the new file to create.
// Bounded like the kernel's own limit, so a loop of links is an error, not a hang.
std::optional<std::string> follow_links(const std::string& path) {
  fs::path at = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (lstat(at.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) {
      return at.string();
    }
    std::error_code error;
    fs::path target = fs::read_symlink(at, error);
    if (error) {
      return std::nullopt;
    }
    at = target.is_absolute() ? target : at.parent_path() / target;
  }
  errno = ELOOP;
  return std::nullopt;
}

bool write_all(int fd, const std::string& text) {
  std::size_t written = 0;
  while (written < text.size()) {
    ssize_t n = write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      return false;
    }
    written += static_cast<std::size_t>(n);
  }
  return true;
}

bool report_failure(const char* what, const std::string& path) {
  std::cerr << fmt::format("rewardc: error: cannot {} '{}': {}\n", what, path,
                           std::strerror(errno));
  return false;
}

// A device, FIFO or socket is written where it is: renaming a file over it would replace,
// say, /dev/null for the whole system.
bool write_in_place(const std::string& shown, const std::string& path, const std::string& text) {
  int fd = open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    return report_failure("open", shown);
  }
  if (!write_all(fd, text)) {
    int saved = errno;
    close(fd);
    errno = saved;
    return report_failure("write", shown);
  }
  if (close(fd) != 0) {
    return report_failure("write", shown);
  }
  return true;
}

}  // namespace

void check_output_is_not_input(const std::string& output, const std::vector<std::string>& inputs) {
  if (output.empty() || output == "-") {
    return;
  }
  std::optional<std::string> target = follow_links(output);
  for (const std::string& input : inputs) {
    if (input.empty() || input == "-") {
      continue;
    }
    std::error_code error;
    bool same = fs::equivalent(output, input, error);
    if (!same && target) {
      std::optional<std::string> input_target = follow_links(input);
      same = input_target &&
             fs::weakly_canonical(*target, error) == fs::weakly_canonical(*input_target, error);
    }
    if (same) {
      throw UsageError{fmt::format(
          "-o '{}' is the input '{}': writing it would destroy what this command reads; name "
          "another file",
          output, input)};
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
    if (!S_ISREG(st.st_mode)) {
      return write_in_place(shown, shown, text);
    }
  }
  std::optional<std::string> resolved = follow_links(shown);
  if (!resolved) {
    return report_failure("follow the link", shown);
  }
  const std::string& path = *resolved;
  std::string temporary = path + ".tmp.XXXXXX";
  int fd = mkstemp(temporary.data());
  auto fail = [&](const char* what) {
    int saved = errno;
    if (fd >= 0) {
      close(fd);
      unlink(temporary.c_str());
    }
    errno = saved;
    return report_failure(what, shown);
  };
  if (fd < 0) {
    return fail("create a file beside");
  }
  if (!write_all(fd, text)) {
    return fail("write");
  }
  // The file takes the permissions a plain create would have given it.
  mode_t mask = umask(0);
  umask(mask);
  if (fchmod(fd, 0666 & ~mask) != 0 || fsync(fd) != 0) {
    return fail("write");
  }
  if (close(fd) != 0) {
    fd = -1;
    unlink(temporary.c_str());
    return fail("write");
  }
  fd = -1;
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    int saved = errno;
    unlink(temporary.c_str());
    errno = saved;
    return fail("write");
  }
  return true;
}

}  // namespace rewardc::driver
