#include "core/worker_thread.h"

#include <utility>

namespace pse {

WorkerThread::WorkerThread() : thread_([this] { Loop(); }) {}

WorkerThread::~WorkerThread() {
  {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return !task_; });
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void WorkerThread::Start(std::function<void()> task) {
  Wait();
  {
    std::lock_guard<std::mutex> lock(mu_);
    task_ = std::move(task);
  }
  cv_.notify_all();
}

void WorkerThread::Wait() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] { return !task_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

bool WorkerThread::Busy() {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<bool>(task_);
}

void WorkerThread::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || task_; });
    if (!task_) return;  // Stopping, nothing left to run.
    lock.unlock();
    std::exception_ptr error;
    try {
      task_();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    task_ = nullptr;
    cv_.notify_all();
  }
}

void RunSideBySide(WorkerThread* worker, std::function<void()> there, const std::function<void()>& here) {
  if (worker == nullptr) {
    here();
    there();
    return;
  }
  worker->Start(std::move(there));
  try {
    here();
  } catch (...) {
    try {
      worker->Wait();
    } catch (...) {  // Here's exception is the one reported.
    }
    throw;
  }
  worker->Wait();
}

}  // namespace pse
