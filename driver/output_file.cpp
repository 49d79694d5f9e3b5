#include "driver/output_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

namespace rewardc::driver {

bool write_output(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::cout << text << std::flush;
    return true;
  }
  std::string temporary = path + ".tmp.XXXXXX";
  int fd = mkstemp(temporary.data());
  auto fail = [&](const char* what) {
    std::cerr << fmt::format("rewardc: error: cannot {} '{}': {}\n", what, path,
                             std::strerror(errno));
    if (fd >= 0) {
      close(fd);
      unlink(temporary.c_str());
    }
    return false;
  };
  if (fd < 0) {
    return fail("create a file beside");
  }
  std::size_t written = 0;
  while (written < text.size()) {
    ssize_t n = write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      return fail("write");
    }
    written += static_cast<std::size_t>(n);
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
