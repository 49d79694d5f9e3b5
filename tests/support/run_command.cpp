#include "tests/support/run_command.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rewardc::testing {

CommandResult run_command(const std::vector<std::string>& argv, const std::string& input,
                          int interrupt_after_ms) {
  const auto started = std::chrono::steady_clock::now();
  int in_pipe[2];
  int out_pipe[2];
  int err_pipe[2];
  if (pipe(in_pipe) != 0 || pipe(out_pipe) != 0 || pipe(err_pipe) != 0) {
    throw std::runtime_error("pipe failed");
  }
  pid_t pid = fork();
  if (pid < 0) {
    throw std::runtime_error("fork failed");
  }
  if (pid == 0) {
    dup2(in_pipe[0], 0);
    dup2(out_pipe[1], 1);
    dup2(err_pipe[1], 2);
    for (int fd : {in_pipe[0], in_pipe[1], out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) {
      close(fd);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) {
      args.push_back(const_cast<char*>(a.c_str()));
    }
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(in_pipe[0]);
  close(out_pipe[1]);
  close(err_pipe[1]);
  // Feed stdin and drain both outputs together so that no pipe fills up and blocks.
  std::signal(SIGPIPE, SIG_IGN);
  std::size_t written = 0;
  int in_fd = in_pipe[1];
  if (input.empty()) {
    close(in_fd);
    in_fd = -1;
  } else {
    fcntl(in_fd, F_SETFL, O_NONBLOCK);
  }
  CommandResult result;
  bool out_open = true;
  bool err_open = true;
  char buffer[65536];
  while (out_open || err_open || in_fd >= 0) {
    pollfd fds[3];
    int n = 0;
    if (out_open) {
      fds[n++] = {out_pipe[0], POLLIN, 0};
    }
    if (err_open) {
      fds[n++] = {err_pipe[0], POLLIN, 0};
    }
    if (in_fd >= 0) {
      fds[n++] = {in_fd, POLLOUT, 0};
    }
    int timeout = -1;
    if (interrupt_after_ms >= 0) {
      const auto elapsed = std::chrono::duration_cast<std::chrono::milliseconds>(
                               std::chrono::steady_clock::now() - started)
                               .count();
      if (elapsed >= interrupt_after_ms) {
        kill(pid, SIGINT);
        interrupt_after_ms = -1;
      } else {
        timeout = static_cast<int>(interrupt_after_ms - elapsed);
      }
    }
    if (poll(fds, static_cast<nfds_t>(n), timeout) < 0) {
      if (errno == EINTR) {
        continue;
      }
      break;
    }
    for (int i = 0; i < n; ++i) {
      if (fds[i].revents == 0) {
        continue;
      }
      if (fds[i].fd == in_fd) {
        ssize_t k = write(in_fd, input.data() + written, input.size() - written);
        if (k > 0) {
          written += static_cast<std::size_t>(k);
        }
        if (k < 0 || written == input.size()) {
          close(in_fd);
          in_fd = -1;
        }
        continue;
      }
      ssize_t k = read(fds[i].fd, buffer, sizeof buffer);
      if (k <= 0) {
        close(fds[i].fd);
        (fds[i].fd == out_pipe[0] ? out_open : err_open) = false;
        continue;
      }
      (fds[i].fd == out_pipe[0] ? result.out : result.err)
          .append(buffer, static_cast<std::size_t>(k));
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

CommandResult run_rewardc(const std::vector<std::string>& args, const std::string& input,
                          int interrupt_after_ms) {
  std::vector<std::string> argv{REWARDC_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_command(argv, input, interrupt_after_ms);
}

std::string source_path(const std::string& relative_path) {
  return std::string(REWARDC_SOURCE_DIR) + "/" + relative_path;
}

std::string read_source_file(const std::string& relative_path) {
  std::ifstream in(source_path(relative_path), std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot read " + relative_path);
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace rewardc::testing
