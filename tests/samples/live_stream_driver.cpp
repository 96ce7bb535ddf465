// live_stream_driver: runs a viewer that listens on a free loopback port and feeds it from a
// sender until the viewer exits (the viewer's live tests; POSIX).
//   live_stream_driver [--timeout S] [--pause P] --run VIEWER ARG... --sender SENDER ARG...
// The --run command must listen on port 0 and print "udp 127.0.0.1:PORT" on stdout (the viewer
// prints "live stream on udp 127.0.0.1:PORT"); its stdout is copied to ours, its stderr is ours.
// Then the --sender command, with every "@PORT@" in its arguments replaced by that port, runs
// over and over (each run is a new stream session, so it does not matter when the viewer starts
// to listen), P seconds apart (default 0), until the viewer exits; the sender is then stopped
// with SIGINT.
// Exit status: the viewer's. 1 with a message when the viewer prints no port, the sender fails,
// or both are still running after S seconds (default 60; both are then killed, with whatever
// they started: each runs in its own process group).
//
//   live_stream_driver [--timeout S] --server-first --run CLIENT ARG... --sender SERVER ARG...
// The other way round, for a server the client connects to (a NatNet server): SERVER starts
// once, must print "command port PORT" on stdout (copied to ours), then CLIENT runs with every
// "@PORT@" replaced; when CLIENT exits, SERVER is stopped with SIGINT. Exit status: CLIENT's.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

int fail(const std::string& message) {
  std::fprintf(stderr, "live_stream_driver: %s\n", message.c_str());
  return 1;
}

constexpr int kInheritStdout = -1;
constexpr int kDiscardStdout = -2;

// Starts `arguments` in a new process group; its stdout goes to `stdout_fd` (or is ours, or
// /dev/null).
pid_t start(const std::vector<std::string>& arguments, int stdout_fd, int close_fd) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid != 0) {
    if (pid > 0) setpgid(pid, pid);  // both sides, so a stop() right away reaches the group
    return pid;
  }
  setpgid(0, 0);
  if (stdout_fd == kDiscardStdout) stdout_fd = open("/dev/null", O_WRONLY);
  if (stdout_fd >= 0) dup2(stdout_fd, STDOUT_FILENO);
  if (close_fd >= 0) close(close_fd);
  std::vector<char*> argv;
  for (const std::string& argument : arguments) argv.push_back(const_cast<char*>(argument.c_str()));
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  std::fprintf(stderr, "live_stream_driver: cannot run %s: %s\n", argv[0], std::strerror(errno));
  _exit(127);
}

void stop(pid_t pid, int signal_number) {
  if (pid <= 0) return;
  kill(-pid, signal_number);  // its group: xvfb-run's X server too
  kill(pid, signal_number);   // in case it had not made its group yet
}

// Waits up to `seconds` for `pid`; kills its group when it does not exit. Returns its status.
int reap(pid_t pid, double seconds) {
  const Clock::time_point give_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(seconds));
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (Clock::now() > give_up) {
      stop(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    usleep(10000);
  }
  return status;
}

int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// The port after `key` once the line is complete, else 0.
int find_port(const std::string& output, const std::string& key = "udp 127.0.0.1:") {
  const size_t at = output.find(key);
  if (at == std::string::npos) return 0;
  size_t end = at + key.size();
  int port = 0;
  while (end < output.size() && output[end] >= '0' && output[end] <= '9')
    port = port * 10 + (output[end++] - '0');
  return end < output.size() && port > 0 && port < 65536 ? port : 0;
}

std::vector<std::string> with_port(std::vector<std::string> arguments, int port) {
  for (std::string& argument : arguments)
    for (size_t at; (at = argument.find("@PORT@")) != std::string::npos;)
      argument.replace(at, 6, std::to_string(port));
  return arguments;
}

// --server-first: the server prints its port, the client runs against it.
int run_server_first(const std::vector<std::string>& client, const std::vector<std::string>& server,
                     double timeout_seconds) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return fail(std::string("pipe: ") + std::strerror(errno));
  const pid_t serving = start(server, pipe_fds[1], pipe_fds[0]);
  close(pipe_fds[1]);
  const Clock::time_point give_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(timeout_seconds));
  std::string output;
  int port = 0;
  while (port == 0 && Clock::now() < give_up) {
    pollfd readable{pipe_fds[0], POLLIN, 0};
    if (poll(&readable, 1, 20) <= 0) continue;
    char chunk[4096];
    const ssize_t got = read(pipe_fds[0], chunk, sizeof chunk);
    if (got <= 0) break;
    fwrite(chunk, 1, static_cast<size_t>(got), stdout);
    output.append(chunk, static_cast<size_t>(got));
    port = find_port(output, "command port ");
  }
  std::fflush(stdout);
  if (port == 0) {
    stop(serving, SIGKILL);
    reap(serving, 5.0);
    return fail("the server printed no \"command port PORT\"");
  }
  // The server's further output is not needed; close our end so it never blocks on it.
  close(pipe_fds[0]);
  const pid_t running = start(with_port(client, port), kInheritStdout, -1);
  int status = 0;
  bool done = false;
  while (!done && Clock::now() < give_up) {
    if (waitpid(running, &status, WNOHANG) == running) done = true;
    else usleep(10000);
  }
  if (!done) {
    stop(running, SIGTERM);
    status = reap(running, 5.0);
  }
  stop(serving, SIGINT);
  reap(serving, 5.0);
  if (!done) return fail("still running after " + std::to_string(timeout_seconds) + " s: stopped");
  return exit_code(status);
}

}  // namespace

int main(int argc, char** argv) {
  double timeout_seconds = 60.0;
  double pause_seconds = 0.0;
  std::vector<std::string> run, sender;
  std::vector<std::string>* target = nullptr;
  bool server_first = false;
  for (int index = 1; index < argc; ++index) {
    const std::string argument = argv[index];
    if (!target && argument == "--server-first") {
      server_first = true;
    } else if (!target && argument == "--timeout" && index + 1 < argc) {
      timeout_seconds = std::atof(argv[++index]);
    } else if (!target && argument == "--pause" && index + 1 < argc) {
      pause_seconds = std::atof(argv[++index]);
    } else if (argument == "--run") {
      target = &run;
    } else if (argument == "--sender") {
      target = &sender;
    } else if (target) {
      target->push_back(argument);
    } else {
      return fail("usage: live_stream_driver [--timeout S] [--pause P] --run VIEWER ARG... --sender SENDER ARG...");
    }
  }
  if (run.empty() || sender.empty()) return fail("both --run and --sender need a command");
  signal(SIGPIPE, SIG_IGN);
  if (server_first) return run_server_first(run, sender, timeout_seconds);

  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return fail(std::string("pipe: ") + std::strerror(errno));
  const pid_t viewer = start(run, pipe_fds[1], pipe_fds[0]);
  close(pipe_fds[1]);
  const Clock::time_point give_up = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(timeout_seconds));
  std::string output;
  int port = 0;
  pid_t streaming = 0;
  Clock::time_point next_sender = Clock::now();
  unsigned sender_runs = 0;
  bool viewer_open = true;  // its stdout
  int viewer_status = 0;
  bool viewer_done = false;
  std::string problem;
  while (!viewer_done) {
    if (Clock::now() > give_up) {
      problem = "still running after " + std::to_string(timeout_seconds) + " s: stopped";
      break;
    }
    if (viewer_open) {
      pollfd readable{pipe_fds[0], POLLIN, 0};
      if (poll(&readable, 1, 20) > 0) {
        char chunk[4096];
        const ssize_t got = read(pipe_fds[0], chunk, sizeof chunk);
        if (got > 0) {
          fwrite(chunk, 1, static_cast<size_t>(got), stdout);
          std::fflush(stdout);
          if (port == 0) {
            output.append(chunk, static_cast<size_t>(got));
            port = find_port(output);
          }
        } else {
          viewer_open = false;
        }
      }
    } else {
      usleep(20000);
    }
    if (streaming > 0) {
      int status = 0;
      if (waitpid(streaming, &status, WNOHANG) == streaming) {
        streaming = 0;
        next_sender = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(pause_seconds));
        if (exit_code(status) != 0) {
          problem = "the sender failed (exit " + std::to_string(exit_code(status)) + ")";
          break;
        }
      }
    }
    if (port > 0 && streaming == 0 && Clock::now() >= next_sender) {
      const std::vector<std::string> arguments = with_port(sender, port);
      // Its stdout is noise here (one banner per run): only the first run's is kept.
      streaming = start(arguments, sender_runs++ == 0 ? kInheritStdout : kDiscardStdout, -1);
    }
    if (waitpid(viewer, &viewer_status, WNOHANG) == viewer) viewer_done = true;
  }
  if (!viewer_done) {
    stop(viewer, SIGTERM);
    viewer_status = reap(viewer, 5.0);
  }
  // The rest of the viewer's output.
  for (char chunk[4096];;) {
    const ssize_t got = read(pipe_fds[0], chunk, sizeof chunk);
    if (got <= 0) break;
    fwrite(chunk, 1, static_cast<size_t>(got), stdout);
  }
  std::fflush(stdout);
  if (streaming > 0) {
    stop(streaming, SIGINT);
    reap(streaming, 5.0);
  }
  if (!problem.empty()) return fail(problem);
  if (port == 0 && exit_code(viewer_status) == 0)
    return fail("the viewer printed no \"udp 127.0.0.1:PORT\"");
  return exit_code(viewer_status);
}
