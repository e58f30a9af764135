#include "graph/context_pool.hpp"

#include "nodes/error.hpp"

namespace surfdiff {

std::vector<std::unique_ptr<ContextPool>> device_pools(std::vector<std::shared_ptr<ocl::Context>> devices) {
  if (devices.empty()) throw InputError("--device", "no OpenCL device");
  std::vector<std::unique_ptr<ContextPool>> pools;
  for (auto& d : devices) pools.push_back(std::make_unique<ContextPool>(std::move(d)));
  return pools;
}

std::vector<std::unique_ptr<ContextPool>> device_pools(const std::string& choice) {
  std::vector<std::shared_ptr<ocl::Context>> contexts;
  for (const ocl::DeviceInfo& d : ocl::choose_devices(choice)) contexts.push_back(ocl::Context::create(d));
  return device_pools(std::move(contexts));
}

std::vector<ContextPool*> pool_pointers(const std::vector<std::unique_ptr<ContextPool>>& pools) {
  std::vector<ContextPool*> out;
  for (const auto& p : pools) out.push_back(p.get());
  return out;
}

}  // namespace surfdiff
