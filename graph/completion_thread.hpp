// Finishing device work off the graph's workers: OpenCL event callbacks run on the driver's
// thread, where some drivers deadlock on any OpenCL call, so the callback only hands the job
// to this class's one thread, which runs the jobs in the order their events completed.
// PoCL's basic device completes commands inside clEnqueue* and may call back on the calling
// thread before when_complete returns: no lock the callback needs is held around it.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

#include <CL/cl.h>

namespace surfdiff {

class CompletionThread {
public:
  // status: CL_COMPLETE, or the negative error the event ended with.
  using Job = std::function<void(cl_int status)>;
  CompletionThread();
  ~CompletionThread();  // runs the jobs still queued, then joins
  CompletionThread(const CompletionThread&) = delete;
  CompletionThread& operator=(const CompletionThread&) = delete;

  // Runs job on the completion thread once event has completed. Takes no reference on event:
  // the caller keeps it alive until the job runs. Throws ocl::Error when the callback cannot be set.
  void when_complete(cl_event event, Job job);

private:
  struct Pending {
    CompletionThread* self;
    Job job;
  };
  static void CL_CALLBACK on_event(cl_event, cl_int status, void* data);
  void push(Job job, cl_int status);
  void loop();

  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::pair<Job, cl_int>> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace surfdiff
