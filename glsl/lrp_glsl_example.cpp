// SPDX-License-Identifier: BSD-3-Clause
// lrp_glsl_example MODEL.lrp OUT.png [WIDTH HEIGHT [SCALE]]: how a real-time program adopts the
// GLSL mirror (docs/glsl.md, "In your own program"): a full-screen fragment shader that includes
// glsl/lrp.glsl and calls lrp_eval() per pixel, the model uploaded by lrp::upload_gpu_view(),
// drawn into a float framebuffer through headless EGL, written as a display-referred PNG.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <epoxy/gl.h>

#include <lrp/lrp.h>

#include "glsl/gpu_engine.h"
#include "src/io/colour_spaces.h"
#include "src/io/image_output.h"

namespace {

const char* kVertex = R"(#version 430
// A triangle covering the screen, from gl_VertexID alone (no attributes).
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

// The fragment shader: the host's own code around lrp_eval(). Texture y runs down the image, as
// the CLI's: row 0 at the top, gl_FragCoord.y up from the bottom.
const char* kFragmentHead = "#version 430\n";
const char* kFragmentMain = R"(
uniform ivec2 origin;   // texture position of the image's top-left corner (whole texels)
uniform float scale;    // texture units per pixel
uniform float rows;     // the image's height in pixels
out vec4 colour;
void main() {
    // Positions as lrp.glsl takes them: a whole texel and a float offset from it, as two floats.
    vec2 x = lrp_position(origin.x, gl_FragCoord.x * scale);
    vec2 y = lrp_position(origin.y, (rows - gl_FragCoord.y) * scale);
    float height;
    vec2 gradient;
    vec4 v = lrp_eval(x, y, false, height, gradient);
    colour = lrp_outputs == 1u ? vec4(v.xxx, 1.0) : vec4(v.rgb, 1.0);
}
)";

bool compile(GLenum kind, const std::string& source, GLuint program, std::string& error) {
    const GLuint s = glCreateShader(kind);
    const char* text = source.c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[1024] = {0};
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        error = std::string("shader: ") + log;
        return false;
    }
    glAttachShader(program, s);
    glDeleteShader(s);
    return true;
}

int fail(const std::string& message) {
    std::fprintf(stderr, "lrp_glsl_example: error: %s\n", message.c_str());
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3 && argc != 5 && argc != 6) {
        std::fprintf(stderr, "usage: lrp_glsl_example MODEL.lrp OUT.png [WIDTH HEIGHT [SCALE]]\n");
        return 2;
    }
    const int w = argc > 3 ? std::atoi(argv[3]) : 768, h = argc > 3 ? std::atoi(argv[4]) : 512;
    const double scale = argc > 5 ? std::atof(argv[5]) : 1.0;
    if (w < 1 || h < 1 || w > 8192 || h > 8192 || !(scale > 0.0)) return fail("bad size or scale");
    std::string error;
    lrp::Model model;
    if (!lrp::read_model(argv[1], model, error)) return fail(error);

    // 1. A context (a host program has its own; this one has none).
    lrp::GpuContext context;
    if (!context.open(-1, error)) return fail(error);
    // 2. The program: lrp.glsl pasted between the host's #version line and its own code.
    const GLuint program = glCreateProgram();
    if (!compile(GL_VERTEX_SHADER, kVertex, program, error) ||
        !compile(GL_FRAGMENT_SHADER, std::string(kFragmentHead) + lrp::gpu_library_source() + kFragmentMain, program,
                 error))
        return fail(error);
    glLinkProgram(program);
    GLint linked = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &linked);
    if (!linked) return fail("the program did not link");
    // 3. The model and the view it is drawn with (unfiltered at scale <= 1; filtered beyond,
    //    eq. M20), uploaded to the two buffers lrp.glsl reads.
    lrp::EvalParams params;
    params.seed = model.seed;
    params.footprint = lrp::pixel_footprint(scale, scale);
    const lrp::EvalPlan plan = lrp::prepare_eval(model, params);
    GLuint buffers[2];
    glGenBuffers(2, buffers);
    if (!lrp::upload_gpu_view(model, plan, buffers[0], buffers[1], error)) return fail(error);
    // 4. Draw into a float framebuffer and read it back.
    GLuint fbo, texture, vao;
    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, w, h);
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return fail("no float framebuffer");
    glGenVertexArrays(1, &vao);  // a core profile draws only with a vertex array bound
    glBindVertexArray(vao);
    glViewport(0, 0, w, h);
    glUseProgram(program);
    glUniform2i(glGetUniformLocation(program, "origin"), 0, 0);
    glUniform1f(glGetUniformLocation(program, "scale"), float(scale));
    glUniform1f(glGetUniformLocation(program, "rows"), float(h));
    glDrawArrays(GL_TRIANGLES, 0, 3);
    std::vector<float> rgba(size_t(w) * h * 4), rgb(size_t(w) * h * 3);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, rgba.data());
    if (glGetError() != GL_NO_ERROR) return fail("OpenGL failed to draw");
    for (int y = 0; y < h; ++y)  // bottom-up rows to top-down
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) rgb[(size_t(h - 1 - y) * w + x) * 3 + c] = rgba[(size_t(y) * w + x) * 4 + c];
    // 5. Scene-linear to the display through OCIO, as `lrpnoise render --preview` does.
    lrp::ColourSpaces spaces;
    lrp::BandedImageWriter png;
    if (!spaces.load(error) || !spaces.to_display(rgb.data(), size_t(w) * h, 3, 3, error) ||
        !png.open_preview(argv[2], w, h, 3, error) || !png.write_band(0, h, rgb.data(), error) || !png.finish(error))
        return fail(error);
    std::printf("lrp_glsl_example: wrote %s (%d x %d, %s)\n", argv[2], w, h, context.device().renderer.c_str());
    return 0;
}
