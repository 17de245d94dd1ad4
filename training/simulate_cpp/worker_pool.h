// Persistent worker threads for stepping a batch of simulations.
//
// Why not a new std::thread per step: start-up cost on every step, and every thread_local scratch
// buffer of the simulator is re-created with each thread. Why hand out work one item at a time
// from an atomic counter instead of fixed slices: on a shared 2-vCPU host one core is often slower
// than the other (other load, throttling), and a fixed half then holds up the whole step.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <unistd.h>

namespace swimkit {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);  // threads in total, the calling thread included
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // The pool's threads exist only in the process that created it (a fork copies none of them).
  bool owned_by_this_process() const { return owner_pid_ == getpid(); }

  // task(i) for every i in [0, n), spread over the workers and the calling thread; returns when all
  // are done. task must not throw (catch inside it).
  void run(int n, const std::function<void(int)>& task);

 private:
  void worker_loop();
  void drain();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int)>* task_ = nullptr;
  int n_ = 0;
  std::atomic<int> next_{0};
  int busy_ = 0;             // workers still in the current round
  uint64_t round_ = 0;       // bumped once per run(): wakes the workers
  bool stop_ = false;
  pid_t owner_pid_;
};

}  // namespace swimkit
