// SPDX-License-Identifier: BSD-3-Clause
#include "cli/gpu_run.h"

#ifdef LRP_HAVE_GPU
#include <vector>

#include "glsl/gpu_engine.h"
#endif

namespace lrp::cli {

#ifdef LRP_HAVE_GPU

namespace {
struct Run : GpuRun {
    GpuEngine engine;
};
}  // namespace

std::unique_ptr<GpuRun> gpu_open(int device, const Model& model, const View& view, std::string& error) {
    auto run = std::make_unique<Run>();
    if (!run->engine.open(device, error) || !run->engine.set_view(model, view, error)) return nullptr;
    run->renderer = run->engine.device().renderer;
    return run;
}

bool gpu_render(GpuRun& run, int64_t x0, int64_t y0, int w, int h, float* out, std::string& error) {
    return static_cast<Run&>(run).engine.render(x0, y0, w, h, out, error);
}

bool gpu_device_lines(std::string& text, std::string& error) {
    std::vector<GpuDevice> devices;
    if (!GpuEngine::list_devices(devices, error)) return false;
    text.clear();
    for (size_t i = 0; i < devices.size(); ++i) {
        const GpuDevice& d = devices[i];
        text += "  " + std::to_string(i) + ": ";
        if (d.usable)
            text += d.vendor + ", " + d.renderer + ", OpenGL " + d.version + (d.software ? " (software)" : "");
        else
            text += std::string(d.software ? "software device" : "device") + ", not usable: " + d.problem;
        text += "\n";
    }
    return true;
}

#else

std::unique_ptr<GpuRun> gpu_open(int, const Model&, const View&, std::string& error) {
    error = "this lrpnoise was built without the GPU engine (LRP_BUILD_GLSL=OFF)";
    return nullptr;
}
bool gpu_render(GpuRun&, int64_t, int64_t, int, int, float*, std::string& error) {
    error = "this lrpnoise was built without the GPU engine";
    return false;
}
bool gpu_device_lines(std::string&, std::string& error) {
    error = "this lrpnoise was built without the GPU engine (LRP_BUILD_GLSL=OFF)";
    return false;
}

#endif

}  // namespace lrp::cli
