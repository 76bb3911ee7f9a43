// A thread that runs its owner's tasks one at a time: Start(task) hands one
// over, Wait() returns when it has run and rethrows what it threw. For work
// split in two halves that join every few milliseconds (the actor's and the
// critic's passes of one minibatch), where a thread per task would cost more
// than the task and a pool would be more than is needed.
//
// One owner thread calls Start and Wait, in turn; not safe for several.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace pse {

class WorkerThread {
 public:
  WorkerThread();
  ~WorkerThread();  // Waits for a started task, then joins.
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  // Runs `task` on the worker. A task already started is waited for first.
  void Start(std::function<void()> task);

  // Blocks until the started task (if any) has run; rethrows its exception.
  void Wait();

  // True while a started task has not finished: for owners that skip work
  // rather than queue it behind the last.
  bool Busy();

 private:
  void Loop();

  std::mutex mu_;
  std::condition_variable cv_;
  std::function<void()> task_;  // Set: started and not yet finished.
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread thread_;  // Last: starts after the members it uses exist.
};

// Runs `there` on `worker` and `here` on the calling thread at once (both on
// the caller, `here` first, when worker is null), and returns when both have
// run. If either throws, the exception (here's first) is rethrown only after
// both have ended, so `there` never outlives what the caller's frame lends it.
void RunSideBySide(WorkerThread* worker, std::function<void()> there, const std::function<void()>& here);

}  // namespace pse
