// SPDX-License-Identifier: BSD-3-Clause
// The lrpnoise subcommands: add_X registers X's options on a CLI11 subcommand (all of them in
// options.cpp), run_X runs it (X_command.cpp); a run returns the process exit status and reports
// errors as one line on stderr.
#pragma once

// CLI11 itself only where options are declared (options.cpp) and parsed (main.cpp).
namespace CLI {
class App;
class Validator;
}  // namespace CLI

#include <lrp/analysis.h>

#include "src/io/image_input.h"
#include "src/io/render_options.h"
#include "trace/trace_request.h"

#include <string>
#include <vector>

namespace lrp::cli {

struct AnalyzeArgs {
    std::string input, output;
    AnalysisOptions options;  // the options bind to its fields; its defaults are the CLI's
    std::string in_colorspace;
    uint64_t max_pixels = kDefaultMaxExamplePixels;
    uint64_t max_memory_mb = 8192;   // --max-memory: refuse an example whose estimate is over it
    std::string histogram = "auto";  // --histogram auto|on|off (eq. M22)
    std::string report;              // --report FILE.png: the contact sheet (cli/report.h)
    std::string structure = "auto";  // --structure auto|R
};
void add_analyze(CLI::App& app, AnalyzeArgs& args);
int run_analyze(const AnalyzeArgs& args);

struct RenderArgs {
    std::string model, output;
    RenderOptions options;  // the view's options bind to its fields; its defaults are the CLI's
    std::string out_colorspace, preview;
    std::string engine = "fast";
    int gpu_device = -1;   // --gpu-device N; -1: the first usable (hardware first)
    std::string udim;      // --udim LIST: a UDIM set (io/udim.h), one EXR per tile
    long long texels = 0;  // --texels N: a tile's texels per UV unit
    bool resume = false;   // --resume: keep the set's tiles already complete
};

struct BenchArgs {
    std::string model, size = "1200x1200", engine = "fast", layer = "all", filter = "box";
    bool gradient = false;
    int threads = 0;
    double seconds = 2.0;
    int gpu_device = -1;
};
void add_bench(CLI::App& app, BenchArgs& args);
int run_bench(const BenchArgs& args);
void add_render(CLI::App& app, RenderArgs& args);
int run_render(const RenderArgs& args);

struct ExportOslArgs {
    std::string model, output, shader_name;
    bool named = false;  // --shader-name given (even empty)
};
void add_export_osl(CLI::App& app, ExportOslArgs& args);
int run_export_osl(const ExportOslArgs& args);

struct ExportMtlxArgs {
    std::string model, output, node_name;
    bool named = false;  // --node-name given (even empty)
};
void add_export_mtlx(CLI::App& app, ExportMtlxArgs& args);
int run_export_mtlx(const ExportMtlxArgs& args);

struct TraceArgs {
    std::string model, mesh, output, frames, preview;
    trace::TraceRequest request;  // the frame's options, from trace/trace_request.h's table
    bool resume = false, stats = false;
};
void add_trace(CLI::App& app, TraceArgs& args);
int run_trace(const TraceArgs& args);

struct InfoArgs {
    std::string model;
    bool gpu = false;  // --gpu: list the EGL devices instead
};

// The engines a build has: "fast", "reference", and "gpu" with LRP_BUILD_GLSL.
std::vector<std::string> engine_names();
// `lrpnoise: error:` line for an engine this build lacks, or "" if `engine` is one it has.
std::string engine_error(const std::string& engine);
void add_info(CLI::App& app, InfoArgs& args);
int run_info(const InfoArgs& args);

// "lrpnoise: error: MESSAGE" on stderr, MESSAGE escaped onto one line; returns the exit
// status for errors (1).
int report_error(const std::string& message);
// The same for a usage error (options that do not go together): exit status 2, as the parser's.
int report_usage(const std::string& message);

// Checks on an option's text before CLI11 converts it, with the spellings of view_text.h:
// CLI11 alone would take "0x10", " 5", "1e3" as integers and "nan" or "inf" as numbers.
CLI::Validator decimal_integer();               // decimal digits only
CLI::Validator finite_number();                 // a finite decimal number
CLI::Validator positive_at_most(double limit);  // a finite number in (0, limit]

}  // namespace lrp::cli
