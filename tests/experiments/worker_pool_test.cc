// The worker pool that sweeps and datasets share: every task runs once whatever the number of
// workers; a task that throws or whose worker dies is reported with its task and how, and the
// others still run (or, with stop_on_failure, no new one starts).
#include "silbench/experiments/workers/worker_pool.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <array>
#include <atomic>
#include <stdexcept>

namespace silbench::experiments {
namespace {

struct Runs {
  std::array<std::atomic<int>, 16> count{};
};

TEST(WorkerPoolTest, EveryTaskRunsOnceWithAnyNumberOfWorkers) {
  for (int workers : {1, 3}) {
    SharedBlock<Runs> runs;
    WorkerPoolOptions o;
    o.workers = workers;
    std::vector<int> done;
    o.on_done = [&](int task) { done.push_back(task); };
    const WorkerPoolResult r = RunWorkerPool(16, o, [&](int task) { ++runs->count[task]; });
    EXPECT_EQ(r.done, 16) << workers << " workers";
    EXPECT_TRUE(r.failed.empty());
    EXPECT_EQ(done.size(), 16u);
    for (int t = 0; t < 16; ++t) EXPECT_EQ(runs->count[t].load(), 1) << "task " << t;
  }
}

TEST(WorkerPoolTest, FailedTasksAreNamedAndTheOthersStillRun) {
  SharedBlock<Runs> runs;
  WorkerPoolOptions o;
  o.workers = 2;
  o.name = [](int task) { return "task " + std::to_string(task); };
  std::vector<std::pair<int, std::string>> failures;
  o.on_failure = [&](int task, const std::string& how) { failures.emplace_back(task, how); };
  const WorkerPoolResult r = RunWorkerPool(10, o, [&](int task) {
    if (task == 3) throw std::runtime_error("a bad cell");
    if (task == 6) ::raise(SIGKILL);  // the worker dies mid-task
    ++runs->count[task];
  });
  EXPECT_EQ(r.done, 8);
  EXPECT_EQ(r.failed, (std::vector<int>{3, 6}));
  ASSERT_EQ(failures.size(), 2u);
  for (const auto& [task, how] : failures) {
    EXPECT_EQ(how, task == 3 ? "exit 1" : "signal 9") << "task " << task;
  }
  for (int t = 0; t < 10; ++t) EXPECT_EQ(runs->count[t].load(), t == 3 || t == 6 ? 0 : 1);
}

TEST(WorkerPoolTest, StopOnFailureStartsNoNewTask) {
  SharedBlock<Runs> runs;
  WorkerPoolOptions o;
  o.workers = 1;
  o.stop_on_failure = true;
  const WorkerPoolResult r = RunWorkerPool(8, o, [&](int task) {
    if (task == 2) throw std::runtime_error("stop here");
    ++runs->count[task];
  });
  EXPECT_EQ(r.failed, (std::vector<int>{2}));
  EXPECT_EQ(r.done, 2);
  for (int t = 3; t < 8; ++t) EXPECT_EQ(runs->count[t].load(), 0) << "task " << t;
}

}  // namespace
}  // namespace silbench::experiments
