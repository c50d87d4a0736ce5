// SPDX-License-Identifier: BSD-3-Clause
// The GPU engine as the commands use it (`--engine gpu`): opened on a device with one view
// uploaded, then asked for blocks. In a build without the GLSL mirror (LRP_BUILD_GLSL off),
// opening fails with a sentence saying so.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <lrp/evaluate.h>

namespace lrp::cli {

struct GpuRun {
    virtual ~GpuRun() = default;
    std::string renderer;  // GL_RENDERER, for the EXR's lrp:engine attribute and bench's JSON
};

// Device `device` (-1: the first usable, hardware first) with `view` of `model` uploaded; null
// and `error` otherwise.
std::unique_ptr<GpuRun> gpu_open(int device, const Model& model, const View& view, std::string& error);

// Pixels [x0, x0 + w) x [y0, y0 + h) of the view into `out` (view_channels() floats per pixel).
bool gpu_render(GpuRun& run, int64_t x0, int64_t y0, int w, int h, float* out, std::string& error);

// The EGL devices, one line each ("N: vendor, renderer, OpenGL version" and what is wrong with an
// unusable one), for `lrpnoise info --gpu`; false and `error` without EGL.
bool gpu_device_lines(std::string& text, std::string& error);

}  // namespace lrp::cli
