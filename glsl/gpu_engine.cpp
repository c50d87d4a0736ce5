// SPDX-License-Identifier: BSD-3-Clause
#include "glsl/gpu_engine.h"

#include <dlfcn.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include "glsl/gpu_pack.h"
#include "glsl/glsl_sources.h"

namespace lrp {

namespace {

// A driver starting needs about this much address space (Mesa's llvmpipe: its LLVM and threads;
// measured, it fails under 650 MB of limit and starts at 800): closer to a limit, an EGL failure
// is reported as memory.
constexpr double kDriverAddressSpaceMb = 512.0;

// libepoxy aborts the process when a library it needs is missing: look for them first. Mesa's EGL
// prints its warnings (a driver it cannot load) on stderr unless told otherwise: the errors here
// say what failed, in one line (a user's own EGL_LOG_LEVEL is kept).
bool libraries_present(std::string& error) {
    setenv("EGL_LOG_LEVEL", "fatal", 0);
    if (!dlopen("libEGL.so.1", RTLD_LAZY | RTLD_GLOBAL))
        return error =
                   "no EGL on this machine (libEGL.so.1 not found; Debian: libegl1 and a driver, e.g. libgl1-mesa-dri)",
               false;
    if (!dlopen("libOpenGL.so.0", RTLD_LAZY | RTLD_GLOBAL) && !dlopen("libGL.so.1", RTLD_LAZY | RTLD_GLOBAL))
        return error = "no OpenGL library on this machine (libOpenGL.so.0 not found; Debian: libopengl0)", false;
    return true;
}

bool enumerate(std::vector<EGLDeviceEXT>& devices, std::string& error) {
    if (!libraries_present(error)) return false;
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration") ||
        !epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device"))
        return error = "EGL cannot enumerate devices (no EGL_EXT_device_enumeration / EGL_EXT_platform_device)", false;
    EGLint n = 0;
    if (!eglQueryDevicesEXT(0, nullptr, &n) || n <= 0) return error = "EGL lists no device", false;
    devices.resize(size_t(n));
    if (!eglQueryDevicesEXT(n, devices.data(), &n)) return error = "EGL could not list its devices", false;
    devices.resize(size_t(n));
    return true;
}

bool device_software(EGLDeviceEXT d) {
    const char* ext = eglQueryDeviceStringEXT(d, EGL_EXTENSIONS);
    return ext && std::strstr(ext, "EGL_MESA_device_software");
}

// Where the process is near an address-space limit (ulimit -v, a farm's memory cap), what is
// left of it, as the end of a sentence; else "". A driver short of memory says so only sometimes
// (EGL_BAD_ALLOC); Mesa's says EGL_NOT_INITIALIZED.
std::string address_space_note() {
    rlimit limit{};
    if (getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return "";
    unsigned long long pages = 0;
    if (FILE* f = std::fopen("/proc/self/statm", "r")) {
        if (std::fscanf(f, "%llu", &pages) != 1) pages = 0;
        std::fclose(f);
    }
    const double used = double(pages) * double(sysconf(_SC_PAGESIZE)) / 1048576.0;
    const double cap = double(limit.rlim_cur) / 1048576.0;
    if (pages == 0 || cap - used > kDriverAddressSpaceMb) return "";
    char text[160];
    std::snprintf(text, sizeof text, "; the process uses %.0f MB of its %.0f MB address-space limit: out of memory",
                  used, cap);
    return text;
}

// What eglGetError() says, as the end of a sentence, and the address space where it is short.
std::string egl_cause(EGLint e) {
    std::string cause;
    switch (e) {
        case EGL_SUCCESS: break;
        case EGL_BAD_ALLOC: cause = " (EGL_BAD_ALLOC: out of memory)"; break;
        case EGL_NOT_INITIALIZED: cause = " (EGL_NOT_INITIALIZED: the driver could not start)"; break;
        case EGL_BAD_DISPLAY: cause = " (EGL_BAD_DISPLAY)"; break;
        default: {
            char text[48];
            std::snprintf(text, sizeof text, " (EGL error 0x%04x)", unsigned(e));
            cause = text;
        }
    }
    return cause + address_space_note();
}

struct Context {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;

    void close() {
        if (display != EGL_NO_DISPLAY) {
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
            eglTerminate(display);
        }
        display = EGL_NO_DISPLAY, context = EGL_NO_CONTEXT;
    }

    // An OpenGL 4.3 core context on `d`, current on this thread, with no surface.
    bool open(EGLDeviceEXT d, GpuDevice& info, std::string& error) {
        display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, d, nullptr);
        EGLint major = 0, minor = 0;
        if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor))
            return error = "EGL could not initialise the device's display" + egl_cause(eglGetError()), false;
        if (!epoxy_has_egl_extension(display, "EGL_KHR_surfaceless_context"))
            return error = "the device's EGL has no surfaceless contexts (EGL_KHR_surfaceless_context)", false;
        if (!eglBindAPI(EGL_OPENGL_API)) return error = "the device's EGL has no desktop OpenGL", false;
        const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
        EGLConfig config = nullptr;
        EGLint configs = 0;
        if (!eglChooseConfig(display, config_attributes, &config, 1, &configs) || configs < 1) {
            if (!epoxy_has_egl_extension(display, "EGL_KHR_no_config_context"))
                return error = "the device's EGL offers no OpenGL configuration", false;
            config = EGL_NO_CONFIG_KHR;
        }
        const EGLint context_attributes[] = {
            EGL_CONTEXT_MAJOR_VERSION,           4,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
        if (context == EGL_NO_CONTEXT)
            return error = "the device offers no OpenGL 4.3 core context (the GPU engine needs compute shaders)", false;
        if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
            return error = "EGL could not make the OpenGL context current", false;
        auto text = [](GLenum e) {
            const GLubyte* s = glGetString(e);
            return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
        };
        info.vendor = text(GL_VENDOR), info.renderer = text(GL_RENDERER), info.version = text(GL_VERSION);
        if (epoxy_gl_version() < 43) return error = "OpenGL " + info.version + " is below 4.3", false;
        return true;
    }
};

// Compiles and links the compute shader; false with the first line of the log.
bool build_program(GLuint& program, std::string& error) {
    const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
    const char* source = gpu_compute_source();
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    auto first_line = [](std::string log) {
        log.erase(std::find(log.begin(), log.end(), '\n'), log.end());
        return log.empty() ? std::string("no log") : log;
    };
    if (!ok) {
        GLint length = 0;
        glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
        std::string log(size_t(std::max(length, 1)), '\0');
        glGetShaderInfoLog(shader, length, nullptr, log.data());
        glDeleteShader(shader);
        return error = "the GPU driver did not compile the compute shader: " + first_line(log.c_str()), false;
    }
    program = glCreateProgram();
    glAttachShader(program, shader);
    glLinkProgram(program);
    glDeleteShader(shader);
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
        std::string log(size_t(std::max(length, 1)), '\0');
        glGetProgramInfoLog(program, length, nullptr, log.data());
        return error = "the GPU driver did not link the compute shader: " + first_line(log.c_str()), false;
    }
    return true;
}

// After a dispatch: a lost context or an error, as a sentence.
bool gl_ok(std::string& error) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) return true;
    if (e == GL_CONTEXT_LOST) return error = "the GPU context was lost", false;
    if (e == GL_OUT_OF_MEMORY) return error = "the GPU ran out of memory", false;
    char buf[64];
    std::snprintf(buf, sizeof buf, "OpenGL error 0x%04x", unsigned(e));
    return error = buf, false;
}

// Pixels per dispatch at most: a long dispatch can trip a driver's watchdog.
constexpr int kDispatchSide = 256;

// Opens device `index` (-1: hardware first, then software; the first that opens) into `ctx`.
bool open_device(int index, Context& ctx, GpuDevice& device, std::string& error) {
    std::vector<EGLDeviceEXT> devices;
    if (!enumerate(devices, error)) return false;
    if (index >= 0) {
        if (size_t(index) >= devices.size())
            return error = "--gpu-device " + std::to_string(index) + ": this machine has " +
                           std::to_string(devices.size()) + " EGL device(s) (lrpnoise info --gpu lists them)",
                   false;
        device.software = device_software(devices[size_t(index)]);
        if (!ctx.open(devices[size_t(index)], device, error)) return false;
        device.usable = true;
        return true;
    }
    std::string first_error;
    for (int pass = 0; pass < 2; ++pass)
        for (EGLDeviceEXT d : devices) {
            if (device_software(d) != (pass == 1)) continue;
            ctx.close();
            device = GpuDevice{};
            device.software = pass == 1;
            std::string why;
            if (ctx.open(d, device, why)) {
                device.usable = true;
                return true;
            }
            if (first_error.empty()) first_error = why;
        }
    return error = first_error.empty() ? "no EGL device opened" : first_error, false;
}

}  // namespace

struct GpuContext::State {
    Context ctx;
    GpuDevice device;
    ~State() { ctx.close(); }
};

GpuContext::GpuContext() = default;
GpuContext::~GpuContext() = default;

bool GpuContext::open(int index, std::string& error) {
    auto s = std::make_unique<State>();
    if (!open_device(index, s->ctx, s->device, error)) return false;
    s_ = std::move(s);
    return true;
}

const GpuDevice& GpuContext::device() const { return s_->device; }

bool upload_gpu_view(const Model& model, const EvalPlan& plan, unsigned view_buffer, unsigned data_buffer,
                     std::string& error, unsigned view_binding, unsigned data_binding) {
    GpuBuffers b;
    if (!pack_gpu_view(model, plan, b, error)) return false;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, view_buffer);
    glBufferData(GL_SHADER_STORAGE_BUFFER, sizeof b.view, &b.view, GL_STATIC_DRAW);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, data_buffer);
    glBufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(b.data.size() * sizeof(float)), b.data.data(), GL_STATIC_DRAW);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, view_binding, view_buffer);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, data_binding, data_buffer);
    return gl_ok(error);
}

struct GpuEngine::State {
    Context ctx;
    GpuDevice device;
    GLuint program = 0, view = 0, data = 0, output = 0, points = 0;
    size_t output_bytes = 0;
    uint32_t channels = 0, aovs = 0;
    double origin[2] = {0, 0}, scale[2] = {1, 1};

    ~State() {
        if (ctx.context != EGL_NO_CONTEXT) {
            GLuint buffers[] = {view, data, output, points};
            glDeleteBuffers(4, buffers);
            if (program) glDeleteProgram(program);
        }
        ctx.close();
    }
};

GpuEngine::GpuEngine() = default;
GpuEngine::~GpuEngine() = default;

bool GpuEngine::list_devices(std::vector<GpuDevice>& out, std::string& error) {
    std::vector<EGLDeviceEXT> devices;
    if (!enumerate(devices, error)) return false;
    out.clear();
    for (EGLDeviceEXT d : devices) {
        GpuDevice info;
        info.software = device_software(d);
        Context c;
        std::string why;
        info.usable = c.open(d, info, why);
        info.problem = why;
        c.close();
        out.push_back(info);
    }
    return true;
}

bool GpuEngine::open(int index, std::string& error) {
    auto s = std::make_unique<State>();
    if (!open_device(index, s->ctx, s->device, error)) return false;
    if (!build_program(s->program, error)) return false;
    GLuint buffers[4];
    glGenBuffers(4, buffers);
    s->view = buffers[0], s->data = buffers[1], s->output = buffers[2], s->points = buffers[3];
    // Every buffer the shader declares is bound, the points too when a render reads none.
    const float none[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, s->points);
    glBufferData(GL_SHADER_STORAGE_BUFFER, sizeof none, none, GL_STATIC_DRAW);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, s->points);
    if (!gl_ok(error)) return false;
    s_ = std::move(s);
    return true;
}

const GpuDevice& GpuEngine::device() const { return s_->device; }

bool GpuEngine::set_view(const Model& model, const View& view, std::string& error) {
    if (!upload_gpu_view(model, view.plan, s_->view, s_->data, error)) return false;
    s_->channels = view_channels(model, view);
    s_->aovs = (view.aovs.height ? 1U : 0U) | (view.aovs.gradient ? 2U : 0U);
    s_->origin[0] = view.origin_x, s_->origin[1] = view.origin_y;
    s_->scale[0] = view.scale_x, s_->scale[1] = view.scale_y;
    return true;
}

namespace {

// One dispatch of w x h invocations and the read-back of its n floats per invocation.
bool dispatch(GLuint program, GLuint view, GLuint data, GLuint output, size_t& output_bytes, int w, int h, uint32_t n,
              float* out, std::string& error) {
    const size_t bytes = size_t(w) * size_t(h) * n * sizeof(float);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, output);
    if (bytes > output_bytes) {
        glBufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(bytes), nullptr, GL_DYNAMIC_READ);
        output_bytes = bytes;
    }
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, view);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, data);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, output);
    glUniform2i(glGetUniformLocation(program, "lrp_size"), w, h);
    glDispatchCompute(GLuint((w + 7) / 8), GLuint((h + 7) / 8), 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, GLsizeiptr(bytes), out);
    return gl_ok(error);
}

}  // namespace

bool GpuEngine::render(int64_t x0, int64_t y0, int w, int h, float* out, std::string& error) {
    State& s = *s_;
    glUseProgram(s.program);
    float origin[4], scale[4];
    split_position(s.origin[0], origin), split_position(s.origin[1], origin + 2);
    split_position(s.scale[0], scale), split_position(s.scale[1], scale + 2);
    glUniform4fv(glGetUniformLocation(s.program, "lrp_origin"), 1, origin);
    glUniform4fv(glGetUniformLocation(s.program, "lrp_scale"), 1, scale);
    glUniform1i(glGetUniformLocation(s.program, "lrp_aovs"), int(s.aovs));
    glUniform1i(glGetUniformLocation(s.program, "lrp_points_mode"), 0);
    std::vector<float> part;
    for (int by = 0; by < h; by += kDispatchSide)
        for (int bx = 0; bx < w; bx += kDispatchSide) {
            const int bw = std::min(kDispatchSide, w - bx), bh = std::min(kDispatchSide, h - by);
            // Pixel indices of the whole image stay below 2^31 (the CLI's sizes are at most 2^20).
            glUniform2i(glGetUniformLocation(s.program, "lrp_first"), int(x0 + bx), int(y0 + by));
            part.resize(size_t(bw) * bh * s.channels);
            if (!dispatch(s.program, s.view, s.data, s.output, s.output_bytes, bw, bh, s.channels, part.data(), error))
                return false;
            for (int j = 0; j < bh; ++j)
                std::memcpy(out + (size_t(by + j) * w + bx) * s.channels, &part[size_t(j) * bw * s.channels],
                            size_t(bw) * s.channels * sizeof(float));
        }
    return true;
}

bool GpuEngine::evaluate_points(const std::vector<double>& xy, float* out, std::string& error) {
    State& s = *s_;
    const int count = int(xy.size() / 2);
    if (count == 0) return true;
    glUseProgram(s.program);
    glUniform1i(glGetUniformLocation(s.program, "lrp_aovs"), int(s.aovs));
    glUniform1i(glGetUniformLocation(s.program, "lrp_points_mode"), 1);
    glUniform2i(glGetUniformLocation(s.program, "lrp_first"), 0, 0);
    std::vector<float> pairs(xy.size() * 2);
    for (size_t i = 0; i < xy.size(); ++i) split_position(xy[i], &pairs[2 * i]);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, s.points);
    glBufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(pairs.size() * sizeof(float)), pairs.data(), GL_STATIC_DRAW);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, s.points);
    const bool ok = dispatch(s.program, s.view, s.data, s.output, s.output_bytes, count, 1, s.channels, out, error);
    glUniform1i(glGetUniformLocation(s.program, "lrp_points_mode"), 0);
    return ok;
}

const char* gpu_compute_source() { return glsl_compute_source(); }
const char* gpu_library_source() { return glsl_library_source(); }

}  // namespace lrp
