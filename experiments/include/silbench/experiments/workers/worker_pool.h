// The one pool of worker processes behind every parallel job (sweep cells, dataset units):
// `workers` forked processes, each taking the next task of 0..tasks-1 from a shared counter and
// running it, for as long as tasks remain. Processes, not threads: Bullet's contact callback and
// Mesa's state are per process, and a crash takes only its worker down. A task's result must
// depend on the task alone (its seed), never on which worker ran it or what ran before.
//
// A task fails when `run` throws (the worker prints "<name> failed: <what>" and exits 1) or when
// its worker dies (a signal); the pool starts a new worker in its place while tasks remain.
// Workers die with the parent (PR_SET_PDEATHSIG), run OpenCV and llvmpipe on one thread each
// (the user's LP_NUM_THREADS wins), and leave without static destructors.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <functional>
#include <new>
#include <string>
#include <vector>

namespace silbench::experiments {

struct WorkerPoolOptions {
  int workers = 1;
  // Once a task failed no worker starts another (one that had just taken a task when the
  // failure happened may still finish it).
  bool stop_on_failure = false;
  // The task's name in the failure messages ("cell d=0.04 v=0.3", "unit 7").
  std::function<std::string(int task)> name;
  // In the parent, as it notices (it polls its workers): a task finished, or failed ("exit 1",
  // "signal 9").
  std::function<void(int task)> on_done;
  std::function<void(int task, const std::string& how)> on_failure;
  std::function<void()> on_tick;  // in the parent, about once a second (progress lines)
  int poll_ms = 50;               // how often the parent looks at its workers
};

struct WorkerPoolResult {
  int done = 0;
  std::vector<int> failed;  // ascending
};

// Runs `run(task)` in the workers for every task, returns when all are done or failed (or,
// with stop_on_failure, when the running ones have finished after a failure).
// tasks <= 0 runs nothing. std::runtime_error when fork, waitpid or mmap fails, or when workers
// keep dying before they take a task.
WorkerPoolResult RunWorkerPool(int tasks, const WorkerPoolOptions& options,
                               const std::function<void(int task)>& run);

// A job's parallel part whose tasks each leave a file behind (a dataset's units, the picking
// job's clusters): tasks named "<noun> <task>" on `workers` processes, stopping at the first
// failure.
struct FileTasks {
  int tasks = 0;
  int workers = 1;
  int poll_ms = 50;
  std::string noun;                           // "unit", "cluster"
  std::function<std::string(int task)> file;  // the path task `task` leaves when it succeeds
  std::function<void()> on_tick;              // progress, about once a second (may be empty)
};
// "" when every task ran and left its file, else the first failure: "<noun> 3 failed (exit 1)"
// or "<noun> 3 is missing". std::runtime_error as RunWorkerPool's.
std::string RunFileTasks(const FileTasks& tasks, const std::function<void(int task)>& run);

// std::runtime_error when mmap fails.
void* MapSharedMemory(std::size_t bytes);  // anonymous, shared with the processes forked later
void UnmapSharedMemory(void* memory, std::size_t bytes);

// One T that the parent and its workers share (counters the workers add to: lock-free atomics
// only).
template <typename T>
class SharedBlock {
 public:
  SharedBlock() : memory_(MapSharedMemory(sizeof(T))), value_(new (memory_) T()) {}
  ~SharedBlock() {
    value_->~T();
    UnmapSharedMemory(memory_, sizeof(T));
  }
  SharedBlock(const SharedBlock&) = delete;
  SharedBlock& operator=(const SharedBlock&) = delete;
  T* get() const { return value_; }
  T* operator->() const { return value_; }

 private:
  void* memory_;
  T* value_;
};

// The number of cores this process may use.
int AvailableCores();

// "exit N" or "signal N" for a waitpid() status (worker failure messages).
std::string DescribeExit(int status);

}  // namespace silbench::experiments
