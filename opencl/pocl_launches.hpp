// Kernel launches on PoCL that keep its cache of work-group functions consistent.
//
// PoCL 3.1's CPU drivers keep the work-group functions they have loaded in one process-wide
// list, keyed by the kernel's build and local size and holding each function's grid width
// (the widest axis of local size × groups). A launch takes the first entry of its kernel and
// local size that is at least as wide as its grid, and puts a new, wider entry at the front
// when none is; the launch's end gives back the first entry of that kernel and local size,
// whatever its width (lib/CL/devices/common.c, pocl_release_dlhandle_cache). So when a launch
// makes a wider entry while launches of the same kernel and local size that took an older
// entry still run on other queues, their ends give back the new entry, whose count reaches
// zero before its own launch ends, and the process aborts ("Assertion `found->ref_count > 0'
// failed"). Three queues of one device launching one kernel with ever wider grids abort every
// time (tests/test_pocl_launches.cpp); a 17-member ensemble aborted in about 1 of 20 runs.
//
// enqueue_on_pocl makes the launches that can add an entry (a grid wider than every earlier
// launch of its program, kernel and local size) alone: it waits until no launch of that kernel
// name and local size runs on any queue, enqueues it while the others wait, and waits for it;
// every other launch only counts itself as running until its event completes.
#pragma once

#include <cstddef>

#include <CL/cl.h>

namespace surfdiff::ocl {

// clEnqueueNDRangeKernel(queue, k, dims, nullptr, global, local, 0, nullptr, nullptr), made
// safe for PoCL 3.1 as above; local must not be null. Throws Error when a call fails.
void enqueue_on_pocl(cl_command_queue queue, cl_kernel k, cl_uint dims, const std::size_t* global,
                     const std::size_t* local);

// The widths of program's earlier launches are forgotten (call before releasing it, so that a
// program made later at the same address starts afresh).
void forget_pocl_program(cl_program program);

// Launches so far that were made alone (each could have added a work-group function entry).
std::size_t pocl_launches_made_alone();

}  // namespace surfdiff::ocl
