// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise: the command (docs/cli.md): analyze, render, info, bench, export-osl, export-mtlx and
// trace, one file per subcommand, their options in options.cpp; this file parses and dispatches.
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include <lrp/engine.h>

#include "cli/commands.h"
#include "cli/signals.h"

namespace {

// The chosen subcommand; whatever a library throws (OpenEXR, OCIO, TBB, std::bad_alloc) ends as
// the one-line error and exit status 1, never as std::terminate.
int run(CLI::App& app, const lrp::cli::AnalyzeArgs& analyze, const lrp::cli::RenderArgs& render,
        const lrp::cli::InfoArgs& info, const lrp::cli::BenchArgs& bench, const lrp::cli::ExportOslArgs& osl,
        const lrp::cli::ExportMtlxArgs& mtlx, const lrp::cli::TraceArgs& trace) {
    try {
        if (app.got_subcommand("analyze")) return lrp::cli::run_analyze(analyze);
        if (app.got_subcommand("render")) return lrp::cli::run_render(render);
        if (app.got_subcommand("info")) return lrp::cli::run_info(info);
        if (app.got_subcommand("bench")) return lrp::cli::run_bench(bench);
#ifdef LRP_HAVE_OSL
        if (app.got_subcommand("export-osl")) return lrp::cli::run_export_osl(osl);
        if (app.got_subcommand("export-mtlx")) return lrp::cli::run_export_mtlx(mtlx);
#endif
#ifdef LRP_HAVE_TRACE
        if (app.got_subcommand("trace")) return lrp::cli::run_trace(trace);
#endif
    } catch (const std::bad_alloc&) {
        return lrp::cli::report_error("out of memory");
    } catch (const std::exception& e) {
        return lrp::cli::report_error(std::string("unexpected failure: ") + e.what());
    } catch (...) {
        return lrp::cli::report_error("unexpected failure");
    }
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    // First: a signal during start-up also ends with the one line and no temporary file.
    lrp::cli::install_signal_handlers();
    CLI::App app{"lrpnoise: Local Random-Phase noise by example (Gilet et al. 2014)", "lrpnoise"};
    app.set_version_flag("--version", "lrpnoise " LRP_VERSION);
    app.require_subcommand(1);
    lrp::cli::AnalyzeArgs analyze;
    lrp::cli::RenderArgs render;
    lrp::cli::InfoArgs info;
    lrp::cli::BenchArgs bench;
    lrp::cli::add_analyze(app, analyze);
    lrp::cli::add_render(app, render);
    lrp::cli::add_info(app, info);
    lrp::cli::add_bench(app, bench);
    lrp::cli::ExportOslArgs osl;
    lrp::cli::ExportMtlxArgs mtlx;
#ifdef LRP_HAVE_OSL
    lrp::cli::add_export_osl(app, osl);
    lrp::cli::add_export_mtlx(app, mtlx);
#endif
    lrp::cli::TraceArgs trace;
#ifdef LRP_HAVE_TRACE
    lrp::cli::add_trace(app, trace);
#endif
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // One line, naming the option; CLI11's own handler would add a second line.
        std::cerr << "lrpnoise: error: " << e.what() << "\n";
        return 2;
    }
    // LRP_ISA forces the kernels' instruction-set path (tests, benchmarks).
    std::string isa_error;
    if (!lrp::apply_isa_environment(isa_error)) {
        std::cerr << "lrpnoise: error: " << isa_error << "\n";
        return 2;
    }
    return run(app, analyze, render, info, bench, osl, mtlx, trace);
}
