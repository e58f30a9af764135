// surfdiff devices: the OpenCL platforms and devices found, and which one --device picks.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "opencl/context.hpp"

namespace surfdiff::app {

Runner add_devices_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("devices", "List the OpenCL devices surfdiff can use");
  auto device = std::make_shared<std::string>("auto");
  cmd->add_option("--device", *device, "Which device 'auto' would choose: cpu, gpu or N");
  return [device]() {
    const auto all = ocl::list_devices();
    const ocl::DeviceInfo chosen = ocl::choose_device(*device);
    for (const auto& d : all) {
      std::printf("%c %d  %-6s %s | %s | %s | %s | %u CUs, %.1f GiB, max work-group %zu\n",
                  d.index == chosen.index ? '*' : ' ', d.index, d.gpu ? "gpu" : "cpu",
                  d.platform.c_str(), d.name.c_str(), d.version.c_str(), d.opencl_c.c_str(),
                  d.compute_units, double(d.global_mem_bytes) / (1024.0 * 1024 * 1024),
                  d.max_work_group);
    }
    std::printf("(* = the device --device %s selects)\n", device->c_str());
    return 0;
  };
}

}  // namespace surfdiff::app
