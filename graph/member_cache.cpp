#include "graph/member_cache.hpp"

#include <algorithm>
#include <stdexcept>

namespace surfdiff {

MemberCache::MemberCache(std::size_t members, MemberRecipe recipe, std::size_t capacity)
    : slots_(members), recipe_(std::move(recipe)), capacity_(std::max<std::size_t>(capacity, 2)) {
  if (!recipe_.structure || !recipe_.options) throw std::invalid_argument("MemberCache: a recipe without structures or options");
}

MemberProducts MemberCache::compute(std::size_t i, const ocl::Context* ctx) const {
  MemberProducts m = prepare_member(recipe_.structure(i), *recipe_.options, "", ctx);
  if (recipe_.finish) recipe_.finish(i, m);
  return m;
}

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
    made = std::make_shared<const MemberProducts>(compute(i, ctx));
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  store_locked(i, made, error);
  ready_.notify_all();
  if (error) std::rethrow_exception(error);
  return made;
}

void MemberCache::store_locked(std::size_t i, std::shared_ptr<const MemberProducts> made,
                               std::exception_ptr error) {
  Slot& slot = slots_.at(i);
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
}

MemberCache::State MemberCache::claim(std::size_t i, std::shared_ptr<const MemberProducts>& products,
                                      std::exception_ptr& error) {
  std::lock_guard<std::mutex> lock(mutex_);
  Slot& slot = slots_.at(i);
  if (slot.computing) return State::Computing;
  if (slot.error) {
    error = slot.error;
    return State::Failed;
  }
  if (slot.products) {
    lru_.remove(i);
    lru_.push_front(i);
    products = slot.products;
    return State::Ready;
  }
  slot.computing = true;
  return State::Claimed;
}

void MemberCache::store(std::size_t i, std::shared_ptr<const MemberProducts> made, std::exception_ptr error) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    store_locked(i, std::move(made), error);
  }
  ready_.notify_all();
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

MemberRecipe prepare_members(std::vector<Structure> members, PairOptions o) {
  auto m = std::make_shared<const std::vector<Structure>>(std::move(members));
  MemberRecipe r;
  r.structure = [m](std::size_t i) -> const Structure& { return m->at(i); };
  r.options = std::make_shared<const PairOptions>(std::move(o));
  return r;
}

}  // namespace surfdiff
