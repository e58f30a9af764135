// Per-member products (structure, density, mesh, potential), computed once and shared by pairs.
#pragma once

#include <condition_variable>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "graph/pair_chain.hpp"

namespace surfdiff {

// How member i's products are made: prepare_member(structure(i), *options, "", ctx) (or its
// steps, stage by stage, in MemberStageNodes), then finish(i, products) when set (a report, a
// caller's own attribute). structure may throw: that is member i's error.
struct MemberRecipe {
  std::function<const Structure&(std::size_t member)> structure;
  std::shared_ptr<const PairOptions> options;
  std::function<void(std::size_t member, MemberProducts&)> finish;
};

class MemberCache {
public:
  // capacity: members kept resident at most (least recently used ones are dropped once no pair
  // holds them; a dropped member is recomputed if asked for again, which recomputations() counts).
  MemberCache(std::size_t members, MemberRecipe recipe, std::size_t capacity);

  // The products of member i: computed by the first caller, waited for by concurrent callers.
  // A member whose computation failed rethrows its error to every caller.
  std::shared_ptr<const MemberProducts> get(std::size_t i, const ocl::Context* ctx);

  // The same without waiting, for a graph node that owns the cache (graph/stage_nodes.hpp):
  // Ready (products set), Failed (error set), Computing (someone else computes it) or Claimed
  // (the caller computes it with compute() and hands the outcome to store()).
  enum class State { Ready, Failed, Computing, Claimed };
  State claim(std::size_t i, std::shared_ptr<const MemberProducts>& products, std::exception_ptr& error);
  MemberProducts compute(std::size_t i, const ocl::Context* ctx) const;  // the recipe, waiting for ctx
  const MemberRecipe& recipe() const { return recipe_; }
  void store(std::size_t i, std::shared_ptr<const MemberProducts> made, std::exception_ptr error);

  std::size_t size() const { return slots_.size(); }  // members
  std::size_t capacity() const { return capacity_; }  // members kept resident at most
  std::size_t computations(std::size_t i) const;  // how often member i was computed
  std::size_t total_computations() const;
  std::size_t resident() const;

private:
  void store_locked(std::size_t i, std::shared_ptr<const MemberProducts> made, std::exception_ptr error);
  struct Slot {
    std::shared_ptr<const MemberProducts> products;
    std::exception_ptr error;
    bool computing = false;
    std::size_t computed = 0;
  };
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<Slot> slots_;
  std::list<std::size_t> lru_;  // resident members, most recent first
  MemberRecipe recipe_;
  std::size_t capacity_;
};

// The recipe of a cache over these structures, for a program that builds its MemberCache
// without EnsembleGraph. It owns its copy of the structures and options; a member outside them
// throws std::out_of_range.
MemberRecipe prepare_members(std::vector<Structure> members, PairOptions o);

}  // namespace surfdiff
