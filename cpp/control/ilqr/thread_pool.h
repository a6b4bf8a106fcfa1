// A fixed set of worker threads that runs parallel-for loops over knots. Workers persist between
// calls, so an iLQR iteration does not pay thread creation per linearization.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace baxter::control {

class ThreadPool {
 public:
  // `threads` >= 1 workers in total; the calling thread is worker 0, so threads - 1 are spawned.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return threads_; }

  // Calls fn(i, worker) for every i in [0, n), spread over the workers; returns when all are done.
  // An exception thrown by fn is rethrown here (the first one), after every worker has stopped.
  void parallel_for(int n, const std::function<void(int, int)>& fn);

 private:
  void worker_loop(int worker);
  void run_items(int worker);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_size_ = 0;
  int next_item_ = 0;
  int busy_ = 0;
  unsigned long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace baxter::control
