// Replacing a file so that a reader never sees half of it and nothing else is lost, for every
// output the project writes (checkpoints, and the command's -o): the new contents go to a
// temporary file beside the target, flushed, then renamed over it.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace rewardc {

// Why a file could not be written: `what` says which step failed, as "cannot create a file
// beside 'out.txt': Permission denied".
class AtomicFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace atomic_file_detail {

inline std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) {
    return ".";
  }
  return slash == 0 ? "/" : path.substr(0, slash);
}

[[noreturn]] inline void fail(const char* what, const std::string& shown, int error) {
  throw AtomicFileError(std::string("cannot ") + what + " '" + shown +
                        "': " + std::strerror(error));
}

}  // namespace atomic_file_detail

// The file a path finally names: symlinks followed (relative targets against the link's own
// folder), even when the last one dangles, since then its target is the new file to create.
// Bounded like the kernel's own limit, so a loop of links is an error (ELOOP), not a hang.
inline std::optional<std::string> resolve_links(const std::string& path) {
  std::string at = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (::lstat(at.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) {
      return at;
    }
    std::string target(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : 255) + 1, '\0');
    const ssize_t n = ::readlink(at.c_str(), target.data(), target.size());
    if (n < 0) {
      return std::nullopt;
    }
    target.resize(static_cast<std::size_t>(n));
    at = !target.empty() && target[0] == '/' ? target
                                             : atomic_file_detail::directory_of(at) + "/" + target;
  }
  errno = ELOOP;
  return std::nullopt;
}

// One replacement of the file `shown` names. The target is what the path finally names
// (resolve_links): a symlink stays a link to the new file. An existing file keeps its
// permissions; a write-protected one (no write permission bit, or none for this user) is
// refused, since renaming over it would replace what `open` could not write; a directory is
// refused. A device, FIFO or socket is written where it is, since renaming a file over it
// would replace, say, /dev/null for the whole system. Construct, write to fd(), then commit();
// a file never committed leaves nothing behind and the target as it was.
class AtomicFile {
 public:
  explicit AtomicFile(std::string shown) : shown_(std::move(shown)) {
    using atomic_file_detail::fail;
    struct stat st {};
    const bool exists = ::stat(shown_.c_str(), &st) == 0;
    if (exists && S_ISDIR(st.st_mode)) {
      fail("write", shown_, EISDIR);
    }
    if (exists && !S_ISREG(st.st_mode)) {
      fd_ = ::open(shown_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd_ < 0) {
        fail("open", shown_, errno);
      }
      in_place_ = true;
      return;
    }
    const std::optional<std::string> resolved = resolve_links(shown_);
    if (!resolved) {
      fail("follow the link", shown_, errno);
    }
    target_ = *resolved;
    mode_t mode = 0;
    if (exists) {
      if ((st.st_mode & 0222) == 0) {
        throw AtomicFileError("cannot write '" + shown_ + "': it is write-protected (mode " +
                              octal(st.st_mode & 07777) +
                              "); make it writable or name another file");
      }
      if (::access(target_.c_str(), W_OK) != 0) {
        fail("write", shown_, errno);
      }
      mode = st.st_mode & 07777;
    } else {
      // A new file takes the permissions a plain create would have given it.
      const mode_t mask = ::umask(0);
      ::umask(mask);
      mode = 0666 & ~mask;
    }
    temporary_ = target_ + ".tmp.XXXXXX";
    fd_ = ::mkstemp(temporary_.data());
    if (fd_ < 0) {
      const int error = errno;
      temporary_.clear();
      fail("create a file beside", shown_, error);
    }
    if (::fchmod(fd_, mode) != 0) {
      abandon_and_fail("write");
    }
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() { abandon(); }

  int fd() const { return fd_; }
  // Whether writes go straight to a device or FIFO, where nothing can be sought or undone.
  bool in_place() const { return in_place_; }

  void write_all(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    std::size_t written = 0;
    while (written < size) {
      const ssize_t n = ::write(fd_, bytes + written, size - written);
      if (n < 0) {
        if (errno == EINTR) {
          continue;
        }
        abandon_and_fail("write");
      }
      written += static_cast<std::size_t>(n);
    }
  }

  // Flushes the new contents and puts them in the target's place, durably.
  void commit() {
    if (in_place_) {
      const int fd = fd_;
      fd_ = -1;
      if (::close(fd) != 0) {
        atomic_file_detail::fail("write", shown_, errno);
      }
      return;
    }
    if (::fsync(fd_) != 0) {
      abandon_and_fail("write");
    }
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) {
      abandon_and_fail("write");
    }
    if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
      abandon_and_fail("write");
    }
    temporary_.clear();
    const int dir = ::open(atomic_file_detail::directory_of(target_).c_str(),
                           O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
      ::fsync(dir);
      ::close(dir);
    }
  }

  // The step `what` failed: nothing is left behind, and the error says so with errno's text.
  [[noreturn]] void abandon_and_fail(const char* what) {
    const int error = errno;
    abandon();
    atomic_file_detail::fail(what, shown_, error);
  }

 private:
  static std::string octal(unsigned mode) {
    char text[8];
    std::snprintf(text, sizeof text, "%04o", mode);
    return text;
  }
  void abandon() {
    if (fd_ >= 0) {
      ::close(fd_);
      fd_ = -1;
    }
    if (!temporary_.empty()) {
      ::unlink(temporary_.c_str());
      temporary_.clear();
    }
  }

  std::string shown_;
  std::string target_;
  std::string temporary_;
  int fd_ = -1;
  bool in_place_ = false;
};

// Writes `text` to `path` through an AtomicFile; throws AtomicFileError.
inline void write_file_atomically(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  file.write_all(text.data(), text.size());
  file.commit();
}

}  // namespace rewardc
