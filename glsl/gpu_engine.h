// SPDX-License-Identifier: BSD-3-Clause
// The GPU engine (docs/glsl.md): the GLSL mirror (glsl/lrp.glsl) run by a compute shader on a
// headless OpenGL 4.3 core context through EGL (a GPU's driver, or Mesa's llvmpipe on the CPU). No
// window system, no environment variables. Errors are returned as one sentence, never thrown; a
// machine without EGL or OpenGL libraries gets an error, not a crash (they are opened at run time).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <lrp/evaluate.h>

namespace lrp {

// An EGL device the engine can run on.
struct GpuDevice {
    std::string vendor, renderer, version;  // GL_VENDOR, GL_RENDERER, GL_VERSION
    bool software = false;                  // EGL_MESA_device_software (llvmpipe)
    bool usable = false;                    // OpenGL 4.3 core or later opened on it
    std::string problem;                    // why not, when not usable
};

// A headless OpenGL 4.3 core context on an EGL device, current on the calling thread while it
// lives (no surface: render into buffers or framebuffer objects). What GpuEngine runs on, and
// what a host program without a context of its own can draw with (glsl/lrp_glsl_example.cpp).
class GpuContext {
  public:
    GpuContext();
    ~GpuContext();
    GpuContext(const GpuContext&) = delete;
    GpuContext& operator=(const GpuContext&) = delete;
    // Device `index` of GpuEngine::list_devices() (-1: the first usable, hardware first).
    bool open(int index, std::string& error);
    const GpuDevice& device() const;

  private:
    struct State;
    std::unique_ptr<State> s_;
};

// Uploads pack_gpu_view(model, plan) (glsl/gpu_pack.h) into two OpenGL buffer objects of the
// current context and binds them to the bindings lrp.glsl reads (LRP_VIEW_BINDING 0 and
// LRP_DATA_BINDING 1 by default): all a program that includes lrp.glsl needs before drawing.
bool upload_gpu_view(const Model& model, const EvalPlan& plan, unsigned view_buffer, unsigned data_buffer,
                     std::string& error, unsigned view_binding = 0, unsigned data_binding = 1);

class GpuEngine {
  public:
    GpuEngine();
    ~GpuEngine();
    GpuEngine(const GpuEngine&) = delete;
    GpuEngine& operator=(const GpuEngine&) = delete;

    // The EGL devices of this machine, in EGL's order (what `--gpu-device N` indexes). False and
    // `error` when there is no EGL, or no device.
    static bool list_devices(std::vector<GpuDevice>& devices, std::string& error);

    // Opens device `index` (-1: the first usable hardware device, else the first usable one),
    // creates the context and compiles the shader. False and `error` otherwise.
    bool open(int index, std::string& error);
    const GpuDevice& device() const;

    // Uploads `model` (which must validate) and `view` (its plan from prepare_evals()).
    bool set_view(const Model& model, const View& view, std::string& error);

    // Pixels [x0, x0 + w) x [y0, y0 + h) of the view into `out`, view_channels() floats per
    // pixel, row stride w of them: what render_reference() and render_fast() write, within the
    // tolerance of docs/glsl.md. The same values whatever the block.
    bool render(int64_t x0, int64_t y0, int w, int h, float* out, std::string& error);

    // The view at points (x, y) in texture units (`xy` holds x0, y0, x1, y1, ...): per point,
    // view_channels() floats, as render() gives a pixel at that position.
    bool evaluate_points(const std::vector<double>& xy, float* out, std::string& error);

  private:
    struct State;
    std::unique_ptr<State> s_;
};

// The compute shader's source as the engine compiles it (glsl/lrp_render.comp with glsl/lrp.glsl
// pasted in), and lrp.glsl itself, for host programs that include it.
const char* gpu_compute_source();
const char* gpu_library_source();

}  // namespace lrp
