#include "cli.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "iahrl/graph/bringup.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/loader.hpp"
#include "iahrl/graph/shm_files.hpp"

namespace iahrl::cli {

namespace {

int g_signal_pipe[2] = {-1, -1};

void on_signal(int sig) {
  const char c = static_cast<char>(sig);
  [[maybe_unused]] auto n = write(g_signal_pipe[1], &c, 1);
}

struct Child {
  std::string name;
  std::vector<std::string> args;  // of `iahrl container`
  const graph::ContainerSpec* spec = nullptr;
  int restarts = 0;
  std::chrono::steady_clock::time_point respawn_at{};  // when waiting to be started again
  bool waiting = false;
  pid_t pid = -1;
  int out = -1;         // read end of its stdout+stderr
  std::string partial;  // an unfinished line
  std::string failure;  // the component it reported as failed
  bool exited = false;
  int status = 0;
};

void emit(Child& c, const std::string& line) {
  static const std::string kFailed = "iahrl-container-failed: ";
  if (line.rfind(kFailed, 0) == 0) {
    c.failure = line.substr(kFailed.size());
    std::fprintf(stderr, "[%s] error: %s\n", c.name.c_str(), c.failure.c_str());
    return;
  }
  std::fprintf(stdout, "[%s] %s\n", c.name.c_str(), line.c_str());
  std::fflush(stdout);
}

// Reads what is available; false at end of file.
bool pump(Child& c) {
  char buf[4096];
  const ssize_t n = read(c.out, buf, sizeof(buf));
  if (n <= 0) {
    if (!c.partial.empty()) emit(c, c.partial);
    c.partial.clear();
    return n < 0 && errno == EINTR;
  }
  c.partial.append(buf, static_cast<std::size_t>(n));
  std::size_t nl;
  while ((nl = c.partial.find('\n')) != std::string::npos) {
    emit(c, c.partial.substr(0, nl));
    c.partial.erase(0, nl + 1);
  }
  return true;
}

pid_t spawn(const std::string& self, const std::vector<std::string>& args, int& out_fd) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(self.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(self.c_str(), argv.data());
    std::fprintf(stderr, "iahrl-container-failed: cannot exec %s: %s\n", self.c_str(),
                 std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  out_fd = fds[0];
  return pid;
}

}  // namespace

void add_recorder(graph::Bringup& bringup, const std::string& out, const std::string& container) {
  auto it = std::find_if(bringup.containers.begin(), bringup.containers.end(),
                         [&](const graph::ContainerSpec& c) { return c.name == container; });
  if (it == bringup.containers.end())
    throw graph::GraphError("--record: the bringup has no container '" + container + "'");
  graph::ComponentSpec spec;
  spec.plugin = "recorder::McapRecorder";
  spec.name = "iahrl_launch_recorder";
  spec.location = "iahrl launch --record";
  spec.params.set("output", YAML::Node(out), "--record");
  it->components.push_back(std::move(spec));
}

// A container killed by a signal leaves its shared-memory files behind (Fast DDS removes them
// only on a clean exit): at the end, remove every segment and port no live process uses
// (iahrl/graph/shm_files.hpp), at least a second old, so that a file another process is
// creating right now is never one. Data-sharing pools stay (`iahrl shm clean` removes them).
void sweep_shared_memory() {
  const graph::ShmSweep s = graph::sweep_dds_shm_files(1.0, "/dev/shm", /*data_sharing=*/false);
  if (s.removed.empty()) return;
  std::fprintf(stderr, "iahrl launch: removed %zu shared-memory files left behind (%.1f MiB)\n",
               s.removed.size(), static_cast<double>(s.bytes) / (1 << 20));
}

int launch(const std::string& file, const std::vector<std::string>& sets,
           const std::string& record) {
  // 1. Validate everything before anything starts.
  std::vector<graph::Override> overrides;
  for (const auto& s : sets) overrides.push_back(graph::parse_override(s));
  const graph::PluginIndex index = graph::PluginIndex::load_default();
  const graph::Bringup bringup = graph::load_bringup(file, overrides, index);

  // 2. One process per container, output prefixed with its name.
  if (pipe(g_signal_pipe) != 0) throw std::runtime_error("pipe failed");
  fcntl(g_signal_pipe[1], F_SETFL, O_NONBLOCK);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (len <= 0) throw std::runtime_error("cannot find my own executable");
  self[len] = '\0';
  std::vector<Child> children;
  if (!record.empty()) {
    if (bringup.containers.empty())
      throw graph::GraphError("--record: the bringup has no container");
    if (std::filesystem::exists(record))
      throw graph::GraphError("--record: " + record + " exists; the recorder writes a new bag");
  }
  for (const auto& c : bringup.containers) {
    std::vector<std::string> args = {"container", file, c.name};
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    if (!record.empty() && &c == &bringup.containers.front())
      args.insert(args.end(), {"--record", record});
    Child child;
    child.name = c.name;
    child.args = args;
    child.spec = &c;
    child.pid = spawn(self, args, child.out);
    children.push_back(std::move(child));
  }

  // 3. Relay output, forward signals, stop the rest when one ends; a failed container with
  //    `respawn: true` is started again instead (after respawn_delay, within its retries).
  bool stopping = false;
  int result = 0;
  auto stop_all = [&](int sig) {
    for (auto& c : children) {
      if (!c.exited) kill(c.pid, sig);
      c.waiting = false;  // a respawn still to come does not happen
    }
  };
  auto running = [&] {
    std::size_t n = 0;
    for (const auto& c : children) n += c.out >= 0 || c.waiting;
    return n;
  };
  while (running() > 0) {
    std::vector<pollfd> fds;
    fds.push_back({g_signal_pipe[0], POLLIN, 0});
    for (auto& c : children) {
      if (c.out >= 0) fds.push_back({c.out, POLLIN, 0});
    }
    int timeout_ms = -1;
    const auto now = std::chrono::steady_clock::now();
    for (const auto& c : children) {
      if (!c.waiting) continue;
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(c.respawn_at - now).count();
      const int ms = static_cast<int>(std::max<int64_t>(0, left));
      timeout_ms = timeout_ms < 0 ? ms : std::min(timeout_ms, ms);
    }
    if (poll(fds.data(), fds.size(), timeout_ms) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds[0].revents & POLLIN) {
      char sig;
      if (read(g_signal_pipe[0], &sig, 1) == 1) {
        stopping = true;
        stop_all(sig);
      }
    }
    for (auto& c : children) {
      if (!c.waiting || stopping || std::chrono::steady_clock::now() < c.respawn_at) continue;
      c.waiting = false;
      ++c.restarts;
      c.failure.clear();
      c.exited = false;
      std::fprintf(stderr, "iahrl launch: starting container '%s' again (restart %d%s)\n",
                   c.name.c_str(), c.restarts,
                   c.spec->respawn_max_retries < 0
                       ? ""
                       : (" of " + std::to_string(c.spec->respawn_max_retries)).c_str());
      c.pid = spawn(self, c.args, c.out);
    }
    for (std::size_t i = 1; i < fds.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      for (auto& c : children) {
        if (c.out != fds[i].fd || pump(c)) continue;
        close(c.out);
        c.out = -1;
        waitpid(c.pid, &c.status, 0);
        c.exited = true;
        const bool ok = WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
        const std::string how = WIFEXITED(c.status)
                                    ? "exit code " + std::to_string(WEXITSTATUS(c.status))
                                    : std::string("signal ") + strsignal(WTERMSIG(c.status));
        if (!ok && !stopping && c.spec->respawn &&
            (c.spec->respawn_max_retries < 0 || c.restarts < c.spec->respawn_max_retries)) {
          std::fprintf(stderr, "iahrl launch: container '%s' failed (%s)%s%s; respawn in %g s\n",
                       c.name.c_str(), how.c_str(), c.failure.empty() ? "" : ": ",
                       c.failure.c_str(), c.spec->respawn_delay_s);
          c.waiting = true;
          c.respawn_at = std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(c.spec->respawn_delay_s));
          continue;
        }
        if (!ok && !(stopping && WIFSIGNALED(c.status))) {
          std::fprintf(stderr, "iahrl launch: container '%s' failed (%s)%s%s%s\n", c.name.c_str(),
                       how.c_str(), c.failure.empty() ? "" : ": ", c.failure.c_str(),
                       c.spec->respawn && !stopping ? "; no respawn left" : "");
          result = 1;
        }
        // A container that ends, done or failed, ends the launch: the others are stopped.
        if (!stopping) {
          stopping = true;
          stop_all(SIGTERM);
        }
      }
    }
  }
  sweep_shared_memory();
  return result;
}

}  // namespace iahrl::cli
