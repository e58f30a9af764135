// An allocator for vectors that a device may use in place (ocl::Context::view_of): blocks
// aligned to kAlignment bytes, and elements left uninitialised by resize(n) (default-
// initialised), since their producer writes every one (no zero fill of a lattice first).
#pragma once

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace surfdiff {

template <class T>
struct DeviceAlignedAllocator {
  using value_type = T;
  // PoCL's CL_DEVICE_MEM_BASE_ADDR_ALIGN (1024 bits); a device that asks for more gets a copy.
  static constexpr std::size_t kAlignment = 128;

  DeviceAlignedAllocator() noexcept = default;
  template <class U>
  DeviceAlignedAllocator(const DeviceAlignedAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kAlignment))); }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t(kAlignment)); }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const DeviceAlignedAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const DeviceAlignedAllocator<U>&) const noexcept {
    return false;
  }
};

using DeviceFloats = std::vector<float, DeviceAlignedAllocator<float>>;

}  // namespace surfdiff
