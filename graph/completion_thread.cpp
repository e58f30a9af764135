#include "graph/completion_thread.hpp"

#include <memory>

#include "opencl/error.hpp"

namespace surfdiff {

CompletionThread::CompletionThread() : thread_([this] { loop(); }) {}

CompletionThread::~CompletionThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  ready_.notify_all();
  thread_.join();
}

void CompletionThread::when_complete(cl_event event, Job job) {
  auto pending = std::make_unique<Pending>(Pending{this, std::move(job)});
  ocl::check(clSetEventCallback(event, CL_COMPLETE, &CompletionThread::on_event, pending.get()),
             "clSetEventCallback");
  pending.release();  // on_event owns it now (it may already have run)
}

// The driver's thread: no OpenCL call here, only the hand-over.
void CL_CALLBACK CompletionThread::on_event(cl_event, cl_int status, void* data) {
  std::unique_ptr<Pending> pending(static_cast<Pending*>(data));
  pending->self->push(std::move(pending->job), status);
}

void CompletionThread::push(Job job, cl_int status) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.emplace_back(std::move(job), status);
  }
  ready_.notify_one();
}

void CompletionThread::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    ready_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
    if (jobs_.empty()) return;  // stopping, and nothing left
    auto [job, status] = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    job(status);
    lock.lock();
  }
}

}  // namespace surfdiff
