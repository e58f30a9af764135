// Splitting an ensemble's pairs across processes: shards (batch arrays) and tiles (MPI work units).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "graph/ensemble.hpp"  // for PairTask, EnsembleOptions, plan_pairs

namespace surfdiff {

// Shard K of N (1 ≤ K ≤ N), as `--shard K/N` writes it.
struct ShardSpec {
  std::size_t index = 1;  // K, 1-based (Slurm's SLURM_ARRAY_TASK_ID convention)
  std::size_t count = 1;  // N
};

// Parses "K/N"; throws InputError(option, ...) unless 1 ≤ K ≤ N.
ShardSpec parse_shard(const std::string& text, const std::string& option = "--shard");
// "journal.shardK-of-N.jsonl": the journal a shard writes in the output directory.
std::string shard_journal_name(const ShardSpec& s);

// A pair's global id: its position in plan_pairs(members, o) order. It depends only on the
// member count and the pair selection/tile options (never on a file offset or on which pairs a
// journal already holds), so every process of a run computes the same ids.
// Shard K of N owns the contiguous id range [⌊(K−1)·P/N⌋, ⌊K·P/N⌋) of the P planned pairs:
// contiguous ranges keep a shard inside few tiles, so it prepares few members.
std::vector<PairTask> shard_pairs(const ShardSpec& s, std::size_t members, const EnsembleOptions& o);
// EnsembleOptions::owns for shard s (true exactly for the pairs shard_pairs lists).
std::function<bool(const PairTask&)> shard_owner(const ShardSpec& s, std::size_t members, const EnsembleOptions& o);

// A tile: the planned pairs with source in block `row` and target in block `column`
// (blocks of `size` consecutive members), in plan order.
struct Tile {
  std::size_t row = 0, column = 0;
  std::vector<PairTask> pairs;
};

// The tiles of an ensemble of `members` members for the pairs in `pairs` (any subset of a plan,
// e.g. the plan less the pairs a journal already holds), with block size `size` ≥ 1. Tiles are
// in row-major block order; empty tiles are left out; pair order inside a tile is kept.
std::vector<Tile> make_tiles(const std::vector<PairTask>& pairs, std::size_t members, std::size_t size);

// Hands tiles out on request (dynamic assignment). A worker gets the next free tile of the row
// it worked on last, so it keeps reusing the same source members; a worker without a row (or
// whose row is used up) starts the first row nobody works on, and only when every row is taken
// joins the row with most tiles left. Not thread-safe: one owner (MPI rank 0) calls it.
class TileDealer {
public:
  TileDealer(std::vector<Tile> tiles, std::size_t workers);
  // The next tile for worker w, or false when none is left.
  bool next(std::size_t worker, Tile& out);
  std::size_t tiles_left() const { return left_; }
  std::size_t pairs_left() const { return pairs_left_; }

private:
  std::vector<std::vector<Tile>> rows_;  // per row block, tiles not yet handed out (in reverse)
  std::vector<std::size_t> workers_on_row_;
  std::vector<long> row_of_worker_;      // −1: none yet
  std::size_t left_ = 0, pairs_left_ = 0;
};

}  // namespace surfdiff
