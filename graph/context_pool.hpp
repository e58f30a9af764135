// OpenCL contexts for concurrent pair chains: each lease has its own queue on the shared device.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "opencl/context.hpp"

namespace surfdiff {

class ContextPool {
public:
  explicit ContextPool(std::shared_ptr<ocl::Context> base) : base_(std::move(base)) {}

  class Lease {
  public:
    Lease(ContextPool& pool, std::shared_ptr<ocl::Context> ctx) : pool_(pool), ctx_(std::move(ctx)) {}
    ~Lease() { pool_.give_back(std::move(ctx_)); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    const ocl::Context* get() const { return ctx_.get(); }

  private:
    ContextPool& pool_;
    std::shared_ptr<ocl::Context> ctx_;
  };

  // A context no other chain holds (a new queue is forked when all are taken).
  Lease acquire() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return Lease(*this, base_->fork());
    std::shared_ptr<ocl::Context> c = std::move(free_.back());
    free_.pop_back();
    return Lease(*this, std::move(c));
  }
  const ocl::Context& base() const { return *base_; }

private:
  void give_back(std::shared_ptr<ocl::Context> c) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(c));
  }
  std::shared_ptr<ocl::Context> base_;
  std::mutex mutex_;
  std::vector<std::shared_ptr<ocl::Context>> free_;
};

// The device list of PairStageNodes' several-device constructor, for programs that wire the
// stage nodes themselves: one pool per context (InputError("--device") when there is none) ...
std::vector<std::unique_ptr<ContextPool>> device_pools(std::vector<std::shared_ptr<ocl::Context>> devices);
// ... or per device of an ocl::choose_devices choice ("all", "0,2", "auto", "cpu", "N"), each
// with a context of its own.
std::vector<std::unique_ptr<ContextPool>> device_pools(const std::string& choice);
// The pools as the raw pointers PairStageNodes takes (the vector keeps owning them).
std::vector<ContextPool*> pool_pointers(const std::vector<std::unique_ptr<ContextPool>>& pools);

}  // namespace surfdiff
