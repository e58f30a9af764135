#include "graph/member_cache.hpp"

#include <algorithm>

namespace surfdiff {

MemberCache::MemberCache(std::size_t members, Compute compute, std::size_t capacity)
    : slots_(members), compute_(std::move(compute)), capacity_(std::max<std::size_t>(capacity, 2)) {}

std::shared_ptr<const MemberProducts> MemberCache::get(std::size_t i, const ocl::Context* ctx) {
  std::unique_lock<std::mutex> lock(mutex_);
  Slot& slot = slots_.at(i);
  ready_.wait(lock, [&] { return !slot.computing; });
  if (slot.error) std::rethrow_exception(slot.error);
  if (slot.products) {
    lru_.remove(i);
    lru_.push_front(i);
    return slot.products;
  }
  slot.computing = true;
  lock.unlock();
  std::shared_ptr<const MemberProducts> made;
  std::exception_ptr error;
  try {
    made = std::make_shared<const MemberProducts>(compute_(i, ctx));
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  slot.computing = false;
  ++slot.computed;
  slot.error = error;
  slot.products = made;
  if (made) {
    lru_.push_front(i);
    while (lru_.size() > capacity_) {  // drop the cache's reference; pairs may still hold it
      slots_[lru_.back()].products.reset();
      lru_.pop_back();
    }
  }
  ready_.notify_all();
  if (error) std::rethrow_exception(error);
  return made;
}

std::size_t MemberCache::computations(std::size_t i) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return slots_.at(i).computed;
}

std::size_t MemberCache::total_computations() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t n = 0;
  for (const Slot& s : slots_) n += s.computed;
  return n;
}

std::size_t MemberCache::resident() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lru_.size();
}

}  // namespace surfdiff
