#include "silbench/experiments/workers/worker_pool.h"

#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <new>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <thread>

namespace silbench::experiments {
namespace {

static_assert(std::atomic<int>::is_always_lock_free, "worker slots need lock-free atomics");

// Per task: 0 pending, 1 running, 2 done (set by its worker).
enum TaskState : int { kPending = 0, kRunning = 1, kDone = 2 };

struct PoolShared {
  std::atomic<int> next{0};
  std::atomic<int> stop{0};
};

// What a worker is on, so that the parent can name the task of a worker that died.
struct WorkerSlot {
  std::atomic<int> task{-1};
};

[[noreturn]] void WorkerMain(int tasks, const WorkerPoolOptions& o, PoolShared* shared,
                             std::atomic<int>* states, WorkerSlot* slot, pid_t parent,
                             const std::function<void(int)>& run) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // a kill -9 of the parent stops its workers too
  if (::getppid() != parent) ::_exit(3);
  cv::setNumThreads(1);
  while (shared->stop.load() == 0) {
    const int task = shared->next.fetch_add(1);
    if (task >= tasks || shared->stop.load() != 0) break;
    slot->task = task;
    states[task] = kRunning;
    try {
      run(task);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "\n%s failed: %s\n", o.name ? o.name(task).c_str() : "a task", e.what());
      if (o.stop_on_failure) shared->stop = 1;
      ::_exit(1);  // no static destructors, no atexit handlers in a worker
    }
    states[task] = kDone;
    slot->task = -1;
  }
  ::_exit(0);
}

}  // namespace

void* MapSharedMemory(std::size_t bytes) {
  void* m = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) throw std::runtime_error("mmap of shared memory failed");
  return m;
}

void UnmapSharedMemory(void* memory, std::size_t bytes) { ::munmap(memory, bytes); }

WorkerPoolResult RunWorkerPool(int tasks, const WorkerPoolOptions& o,
                               const std::function<void(int)>& run) {
  WorkerPoolResult result;
  if (tasks <= 0) return result;
  const int workers = std::clamp(o.workers, 1, tasks);
  // Software rendering, one thread per worker: llvmpipe's own threads only contend for the
  // cores the other workers use. The user's setting wins.
  ::setenv("LP_NUM_THREADS", "0", 0);
  SharedBlock<PoolShared> shared;
  const std::size_t state_bytes = sizeof(std::atomic<int>) * static_cast<std::size_t>(tasks);
  const std::size_t slot_bytes = sizeof(WorkerSlot) * static_cast<std::size_t>(workers);
  auto* states = static_cast<std::atomic<int>*>(MapSharedMemory(state_bytes));
  auto* slots = static_cast<WorkerSlot*>(MapSharedMemory(slot_bytes));
  for (int t = 0; t < tasks; ++t) new (&states[t]) std::atomic<int>(kPending);
  for (int w = 0; w < workers; ++w) new (&slots[w]) WorkerSlot();

  const pid_t parent = ::getpid();
  std::map<pid_t, int> running;  // pid -> slot
  int idle_deaths = 0;           // workers that died on no task (they cannot name one)
  std::vector<bool> reported(static_cast<std::size_t>(tasks), false);
  auto start = [&](int w) {
    std::fflush(nullptr);
    slots[w].task = -1;
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) WorkerMain(tasks, o, shared.get(), states, &slots[w], parent, run);
    running[pid] = w;
  };
  auto report_done = [&]() {
    for (int t = 0; t < tasks; ++t) {
      if (!reported[static_cast<std::size_t>(t)] && states[t].load() == kDone) {
        reported[static_cast<std::size_t>(t)] = true;
        ++result.done;
        if (o.on_done) o.on_done(t);
      }
    }
  };
  try {
    for (int w = 0; w < workers; ++w) start(w);
    auto last_tick = std::chrono::steady_clock::now();
    while (!running.empty()) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid > 0) {
        auto it = running.find(pid);
        if (it == running.end()) continue;
        const int w = it->second;
        running.erase(it);
        report_done();
        const int task = slots[w].task.load();
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok && task >= 0 && !reported[static_cast<std::size_t>(task)]) {
          reported[static_cast<std::size_t>(task)] = true;
          result.failed.push_back(task);
          if (o.stop_on_failure) shared->stop = 1;
          if (o.on_failure) o.on_failure(task, DescribeExit(status));
        }
        if (!ok && task < 0 && ++idle_deaths > 4 * workers) {
          throw std::runtime_error("worker processes keep dying before they take a task (" +
                                   DescribeExit(status) + ")");
        }
        if (!ok && shared->stop.load() == 0 && shared->next.load() < tasks) start(w);
        continue;
      }
      if (pid < 0 && errno != EINTR) throw std::runtime_error("waitpid failed");
      report_done();
      const auto now = std::chrono::steady_clock::now();
      if (o.on_tick && now - last_tick >= std::chrono::milliseconds(1000)) {
        last_tick = now;
        o.on_tick();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(o.poll_ms));
    }
  } catch (...) {
    shared->stop = 1;
    for (const auto& [pid, w] : running) {
      int status = 0;
      ::waitpid(pid, &status, 0);  // the workers finish the task they are on
    }
    UnmapSharedMemory(states, state_bytes);
    UnmapSharedMemory(slots, slot_bytes);
    throw;
  }
  report_done();
  // A worker that died between taking a task and naming it in its slot leaves that task
  // neither done nor failed: it failed.
  const int taken = std::min(shared->next.load(), tasks);
  for (int t = 0; t < taken; ++t) {
    if (reported[static_cast<std::size_t>(t)]) continue;
    reported[static_cast<std::size_t>(t)] = true;
    result.failed.push_back(t);
    if (o.on_failure) o.on_failure(t, "its worker died");
  }
  std::sort(result.failed.begin(), result.failed.end());
  UnmapSharedMemory(states, state_bytes);
  UnmapSharedMemory(slots, slot_bytes);
  return result;
}

int AvailableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

std::string DescribeExit(int status) {
  return WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                             : "exit " + std::to_string(WEXITSTATUS(status));
}

std::string RunFileTasks(const FileTasks& t, const std::function<void(int task)>& run) {
  WorkerPoolOptions pool;
  pool.workers = t.workers;
  pool.stop_on_failure = true;  // the workers already running finish their task and stop
  pool.poll_ms = t.poll_ms;
  pool.name = [&t](int task) { return t.noun + " " + std::to_string(task); };
  std::string failure;
  pool.on_failure = [&](int task, const std::string& how) {
    if (failure.empty()) failure = t.noun + " " + std::to_string(task) + " failed (" + how + ")";
  };
  pool.on_tick = t.on_tick;
  RunWorkerPool(t.tasks, pool, run);
  for (int task = 0; task < t.tasks && failure.empty(); ++task) {
    std::error_code ec;
    if (!std::filesystem::exists(t.file(task), ec)) {
      failure = t.noun + " " + std::to_string(task) + " is missing";
    }
  }
  return failure;
}

}  // namespace silbench::experiments
