// The messages between the ensemble's stage nodes (graph/stage_nodes.hpp): small values that
// hold the stages' products through shared_ptr<const ...>, so a product is made once, never
// changed, and freed when the last message holding it is gone. A stage that fails sets the
// message's error instead of throwing: the stages after it pass it on, and the pair is recorded
// failed while the graph runs on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>

#include "graph/pair_stages.hpp"

namespace surfdiff {

struct PairTask {
  std::size_t source = 0, target = 0;
};

// The member stage's input: compute member i's products.
struct MemberRequest {
  std::size_t member = 0;
};

// The member stage's output: member i's products, or the error that stopped them.
struct MemberMessage {
  std::size_t member = 0;
  std::shared_ptr<const MemberProducts> products;
  std::exception_ptr error;
};

struct MemberDraft;  // graph/member_chain.hpp

// A member on its way through the member stages: the draft is filled stage by stage (the one
// mutable product of the graph: only the stage that holds the message touches it).
struct MemberFlow {
  std::size_t member = 0;
  std::shared_ptr<MemberDraft> draft;
  std::exception_ptr error;  // set: a stage failed, the later ones pass the message on
  bool ok() const { return !error; }
};

// The walkways (GVF and reach density per node) of a pair on its device: made by map, used by
// map and refine, freed when the pair leaves its device.
struct PairWalkways {
  std::shared_ptr<const ocl::Buffer> onto_T, back_to_S;
};

// A refinement level on its way: split, then (walked) both walks' paths.
struct RefineWalks {
  RefineLevel level;
  bool walked = false;
  VertexPaths onto_T, back_to_S;
  double t_back = 0;  // ms, from the first walk's enqueue to the second's completion
};

// One pair on its way through the pair stages; each stage fills its own product.
struct PairFlow {
  PairTask task;
  std::shared_ptr<const MemberProducts> source, target;  // the member stage's
  std::shared_ptr<const PairAlignment> alignment;         // align
  std::shared_ptr<const PairGeometry> geometry;           // lattice
  std::shared_ptr<const PairField> field;                 // gvf
  std::shared_ptr<const PairMapping> mapping;             // map, then refine
  std::shared_ptr<const PairWalkways> walkways;           // map (on the pair's device)
  std::shared_ptr<const RefineWalks> refining;            // refine: the level in progress
  std::shared_ptr<const PairResult> result;               // measure
  std::string error;  // set: a stage failed, the later ones pass the message on
  int device = -1;    // the device its device stages ran on (index into the stage's devices)
  // Placement's bookkeeping: the devices that failed it (bit d), what they said, and whether
  // the pair had failed before it reached a device (then no device is to blame).
  std::uint64_t failed_on = 0;
  std::string device_errors;
  bool failed_before_device = false;
  bool ok() const { return error.empty(); }
};

// The message of an exception (what() for std::exception, "unknown error" otherwise).
std::string error_text(const std::exception_ptr& e);

}  // namespace surfdiff
