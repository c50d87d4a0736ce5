// SPDX-License-Identifier: BSD-3-Clause
// The Python module lrpnoise._lrpnoise (docs/python.md): analyse, inspect, render regions and
// sample points into numpy. A thin layer: every option is checked, every figure derived and
// every message written by the library or by io/ (render_options.h, image_input.h,
// core/model_info.h), exactly as for `lrpnoise`; this file converts Python values to those
// calls and the library's errors to exceptions (ValueError: arguments, model contents;
// OSError: files). Nothing below lets a C++ exception or an abort reach Python: the library
// returns its errors, and pybind11 turns what it throws itself (bad_alloc) into Python's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <lrp/lrp.h>

#include "src/analysis/example_file.h"
#include "src/core/atomic_file.h"
#include "src/core/model_info.h"
#include "src/core/text.h"
#include "src/io/colour_spaces.h"
#include "src/io/image_input.h"
#include "src/io/render_options.h"
#ifdef LRP_HAVE_TRACE
#include <unistd.h>

#include <cerrno>
#include <set>

#include "trace/trace_job.h"
#endif

namespace py = pybind11;

namespace lrp::python {

namespace {

// Messages leave as the CLI prints them: one printable line.
[[noreturn]] void raise_value(const std::string& message) { throw py::value_error(printable(message)); }

[[noreturn]] void raise_os(const std::string& message) {
    PyErr_SetString(PyExc_OSError, printable(message).c_str());
    throw py::error_already_set();
}

[[noreturn]] void raise_read(const std::string& message, ReadFault fault) {
    if (fault == ReadFault::File) raise_os(message);
    raise_value(message);
}

// A path argument: str, bytes or os.PathLike, as Python's own file functions take it: the file
// system's bytes (os.fsencode, so a bytes path that is not UTF-8 names its file, and a str from
// os.fsdecode round-trips), and a NUL refused as open() refuses it (it would cut the path short
// and name another file).
std::string path_arg(const py::handle& path) {
    const py::module_ os = py::module_::import("os");
    const py::bytes raw = os.attr("fsencode")(os.attr("fspath")(path));
    std::string p = raw;
    if (p.find('\0') != std::string::npos) throw py::value_error("embedded null byte in the path");
    return p;
}

bool is_path(const py::handle& h) {
    return py::isinstance<py::str>(h) || py::isinstance<py::bytes>(h) || py::hasattr(h, "__fspath__");
}

// A Python int for a C++ integer option, saturated: out of the type's range it stays out of the
// option's range, so the library's check names it with its own message.
long long int_arg(const py::handle& value, const char* name) {
    if (py::isinstance<py::bool_>(value) || !PyIndex_Check(value.ptr()))
        throw py::type_error(std::string(name) + " must be an int, not " +
                             std::string(py::str(py::type::handle_of(value).attr("__name__"))));
    int overflow = 0;
    py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
    if (!index) throw py::error_already_set();
    const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    if (overflow) return overflow > 0 ? LLONG_MAX : LLONG_MIN;
    if (v == -1 && PyErr_Occurred()) throw py::error_already_set();
    return v;
}

uint32_t u32_arg(const py::handle& value, const char* name) {
    return uint32_t(std::clamp<long long>(int_arg(value, name), 0, UINT32_MAX));
}

double float_arg(const py::handle& value, const char* name) {
    if (py::isinstance<py::bool_>(value) ||
        (!PyFloat_Check(value.ptr()) && !PyIndex_Check(value.ptr()) && !py::hasattr(value, "__float__")))
        throw py::type_error(std::string(name) + " must be a number, not " +
                             std::string(py::str(py::type::handle_of(value).attr("__name__"))));
    const double v = PyFloat_AsDouble(value.ptr());
    if (v == -1.0 && PyErr_Occurred()) {
        // An int too large for a double is simply out of every range.
        if (!PyErr_ExceptionMatches(PyExc_OverflowError)) throw py::error_already_set();
        PyErr_Clear();
        return PyObject_RichCompareBool(value.ptr(), py::int_(0).ptr(), Py_LT) == 1 ? -HUGE_VAL : HUGE_VAL;
    }
    return v;
}

// The text forms the command line takes (view_text.h), so that the one check there decides:
// an int's decimal digits, a float's shortest round-trip spelling (exact: from_chars reads it
// back to the same double).
std::string int_text(const py::handle& value, const char* name) {
    if (py::isinstance<py::bool_>(value) || !PyIndex_Check(value.ptr()))
        throw py::type_error(std::string(name) + " must be an int, not " +
                             std::string(py::str(py::type::handle_of(value).attr("__name__"))));
    return py::str(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())));
}

std::string origin_text(const py::handle& origin) {
    if (!py::isinstance<py::sequence>(origin) || py::isinstance<py::str>(origin))
        throw py::type_error("origin must be a pair of numbers (x, y)");
    std::string text;
    for (const py::handle& v : py::reinterpret_borrow<py::sequence>(origin))
        text += (text.empty() ? "" : ",") + std::string(py::repr(py::float_(float_arg(v, "origin"))));
    return text;
}

std::vector<std::string> aov_list(const py::handle& aov) {
    if (py::isinstance<py::str>(aov)) return {aov.cast<std::string>()};
    std::vector<std::string> names;
    for (const py::handle& name : py::iter(aov)) {
        if (!py::isinstance<py::str>(name)) throw py::type_error("aov must be a sequence of names (str)");
        names.push_back(name.cast<std::string>());
    }
    return names;
}

// A model as Python holds it: immutable, shared with the point evaluators made for it.
struct Points {
    EvalParams params;
    std::shared_ptr<const Model> model;
    std::unique_ptr<PointEvaluator> evaluator;
};

// The last render's prepared view: a region of the same texture (another origin, the same scale,
// filter, seed, layer and turbulence: tiles of a larger image) reuses its plan, which takes 1.5 ms
// to prepare for brick.png's model (make_view), as long as 45000 pixels take on two cores.
struct Prepared {
    ViewRequest request;
    View view;
};

struct PyModel {
    std::shared_ptr<const Model> model;
    std::string path;    // the file it was read from; empty when analysed
    uint64_t bytes = 0;  // that file's size, or the size of its encoding
    mutable std::mutex mutex;
    mutable std::shared_ptr<const Points> points;  // the last view's evaluator (levels prepared on use)
    mutable std::shared_ptr<const Prepared> prepared;

    PyModel(Model m, std::string file, uint64_t size)
        : model(std::make_shared<const Model>(std::move(m))), path(std::move(file)), bytes(size) {}

    std::shared_ptr<const Points> points_for(const EvalParams& params) const {
        std::lock_guard<std::mutex> lock(mutex);
        if (points && points->params.seed == params.seed && points->params.layer == params.layer &&
            points->params.turbulence == params.turbulence)
            return points;
        auto p = std::make_shared<Points>();
        p->params = params, p->model = model;
        p->evaluator = std::make_unique<PointEvaluator>(*model, params);
        return points = p;
    }

    // make_render_view(), the plan from the last view when only the origin differs.
    View view_for(const ViewRequest& request, const AovRequest& aov) const {
        std::shared_ptr<const Prepared> last;
        {
            std::lock_guard<std::mutex> lock(mutex);
            last = prepared;
        }
        const ViewRequest* r = last ? &last->request : nullptr;
        if (!r || r->scale != request.scale || r->filter != request.filter || r->seed != request.seed ||
            r->layer != request.layer || r->turbulence != request.turbulence) {
            auto p = std::make_shared<Prepared>();
            p->request = request, p->view = make_view(*model, request);
            std::lock_guard<std::mutex> lock(mutex);
            last = prepared = p;
        }
        View view = last->view;
        view.origin_x = request.origin_x, view.origin_y = request.origin_y;
        set_aov_planes(view, aov);
        return view;
    }
};

int thread_count(int threads) { return threads > 0 ? threads : tbb::info::default_concurrency(); }

// ---- analyze

std::unique_ptr<PyModel> analyze_py(const py::object& source, const py::object& cosines, const py::object& strata,
                                    const py::object& structure, const py::object& colors, bool grey,
                                    const py::object& in_colorspace, const py::object& seed,
                                    const py::object& histogram, const py::object& max_kb) {
    AnalysisOptions opt;
    opt.cosines = u32_arg(cosines, "cosines");
    opt.strata = u32_arg(strata, "strata");
    // "auto" (the default) or r.
    if (py::isinstance<py::str>(structure)) {
        if (structure.cast<std::string>() != "auto") raise_value("structure must be \"auto\" or a number in [0, 1]");
        opt.structure = kStructureAuto;
    } else {
        opt.structure = float_arg(structure, "structure");
        if (!(opt.structure >= 0.0 && opt.structure <= 1.0)) raise_value("structure proportion r must be in [0, 1]");
    }
    opt.colors = u32_arg(colors, "colors");
    opt.grey = grey;
    // "auto" (the default), True (all of the table) or False (Gaussian values).
    if (py::isinstance<py::str>(histogram)) {
        if (histogram.cast<std::string>() != "auto") raise_value("histogram must be \"auto\", True or False");
        opt.histogram_strength = kHistogramAuto;
    } else if (py::isinstance<py::bool_>(histogram)) {
        opt.histogram = histogram.cast<bool>();
        opt.histogram_strength = 1.0;
    } else {
        throw py::type_error("histogram must be \"auto\" or a bool, not " +
                             std::string(py::str(py::type::handle_of(histogram).attr("__name__"))));
    }
    opt.max_kb = float_arg(max_kb, "max_kb");
    std::string error;
    const long long s = int_arg(seed, "seed");
    if (!seed_option(s, error, false)) raise_value(error);
    opt.seed = uint32_t(s);
    if (!check_analysis_options(opt, error)) raise_value(error);
    ReadOptions ro;
    if (!in_colorspace.is_none()) {
        if (!py::isinstance<py::str>(in_colorspace)) throw py::type_error("in_colorspace must be a str or None");
        ro.in_colorspace = in_colorspace.cast<std::string>();
    }
    ColourSpaces spaces;
    ReadFault fault = ReadFault::None;
    if (!load_input_spaces(spaces, ro.in_colorspace, error, &fault)) raise_read(error, fault);
    ro.spaces = &spaces;

    Image image;
    std::string colorspace, path;
    if (is_path(source)) {
        path = path_arg(source);
        // Read with the GIL held: read_example sends descriptor 2 to a file meanwhile (what a
        // format library prints becomes the error), and Python threads would write there too.
        if (!read_example(path, image, colorspace, error, ro, &fault)) raise_read(error, fault);
    } else {
        py::array a = py::array::ensure(source);
        if (!a || a.dtype().kind() == 'O') {
            PyErr_Clear();
            throw py::type_error("image must be a numpy array (H x W or H x W x C) or a path");
        }
        if (a.ndim() != 2 && a.ndim() != 3)
            raise_value("image must be H x W or H x W x C, not " + std::to_string(a.ndim()) + "-dimensional");
        PixelBuffer px;
        const py::dtype dt = a.dtype();
        const char kind = dt.kind();
        const size_t size = size_t(dt.itemsize());
        if (kind == 'u' && size == 1)
            px.type = PixelType::UInt8;
        else if (kind == 'u' && size == 2)
            px.type = PixelType::UInt16;
        else if (kind == 'f' && size == 2)
            px.type = PixelType::Half;
        else if (kind == 'f' && size == 4)
            px.type = PixelType::Float;
        else if (kind == 'f' && size == 8)
            px.type = PixelType::Double;
        else
            raise_value("image of dtype " + py::str(py::handle(dt)).cast<std::string>() +
                        ": uint8 or uint16 (sRGB) or float16, float32, float64 (scene-linear) expected");
        // A pixel's values must be contiguous (OpenImageIO's conversion steps by pixels and rows).
        if (a.ndim() == 3 && a.strides(2) != py::ssize_t(size)) a = py::array::ensure(a, py::array::c_style);
        if (!dt.attr("isnative").cast<bool>())
            a = py::array::ensure(a.attr("astype")(dt.attr("newbyteorder")("=")), py::array::c_style);
        auto side = [](py::ssize_t n) { return int(std::min<py::ssize_t>(n, INT_MAX)); };
        px.data = a.data();
        px.height = side(a.shape(0)), px.width = side(a.shape(1));
        px.nchannels = a.ndim() == 3 ? side(a.shape(2)) : 1;
        px.ystride = a.strides(0), px.xstride = a.strides(1);
        bool ok;
        {
            py::gil_scoped_release release;
            ok = example_from_pixels(px, image, colorspace, error, ro);
        }
        if (!ok) raise_value(error);
    }
    Model model;
    std::string note;
    // On a thread of its own, the GIL released: this one looks at Ctrl-C (and other signals)
    // every 0.1 s, and a KeyboardInterrupt stops the analysis at its next step.
    std::atomic<bool> cancel{false};
    opt.cancel = &cancel;
    bool ok = false, interrupted = false;
    {
        py::gil_scoped_release release;
        std::future<bool> done =
            std::async(std::launch::async, [&] { return analyze_example_file(image, path, opt, model, error, &note); });
        while (done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
            if (interrupted) continue;
            py::gil_scoped_acquire acquire;
            if (PyErr_CheckSignals() != 0) interrupted = true, cancel = true;
        }
        ok = done.get();
    }
    if (interrupted) throw py::error_already_set();
    if (!ok) raise_value(error);
    if (!note.empty() &&
        PyErr_WarnEx(PyExc_UserWarning,
                     printable("lrpnoise: note: " + (path.empty() ? "" : path + ": ") + note).c_str(), 1) < 0)
        throw py::error_already_set();
    const size_t bytes = encode_model(model).size();
    return std::make_unique<PyModel>(std::move(model), std::string(), bytes);
}

// ---- Model

std::unique_ptr<PyModel> read_py(const py::object& file) {
    const std::string path = path_arg(file);
    Model model;
    std::string error;
    ReadFault fault = ReadFault::None;
    bool ok;
    {
        py::gil_scoped_release release;
        ok = read_model(path, model, error, &fault);
    }
    if (!ok) raise_read(error, fault);
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    const uint64_t bytes = ec ? encode_model(model).size() : uint64_t(size);
    return std::make_unique<PyModel>(std::move(model), path, bytes);
}

void write_py(const PyModel& m, const py::object& file) {
    const std::string path = path_arg(file);
    std::string error;
    bool ok;
    {
        py::gil_scoped_release release;
        ok = check_output_path(path, {}, error) && write_model(path, *m.model, error);
    }
    if (!ok) raise_os(error);
}

py::object info_py(const PyModel& m) {
    return py::module_::import("json").attr("loads")(model_info_json(*m.model, m.path, m.bytes));
}

py::array_t<float> palette_py(const PyModel& m) {
    const Palette& p = m.model->palette;
    py::array_t<float> out({py::ssize_t(p.size()), py::ssize_t(3)});
    if (p.size()) std::memcpy(out.mutable_data(), p.colour.data(), p.size() * 3 * sizeof(float));
    return out;
}

// The AOVs of `aov`, checked, and the image's channels.
std::vector<std::string> render_channels(const Model& model, RenderOptions& o, const py::handle& aov, AovRequest& a) {
    o.aovs = aov_list(aov);
    std::vector<std::string> names;
    std::string error;
    if (!aov_request(o, a, error) || !channel_names(model, a, names, error)) raise_value(error);
    return names;
}

py::list channel_names_py(const PyModel& m, const py::object& aov) {
    RenderOptions o;
    AovRequest a;
    return py::cast(render_channels(*m.model, o, aov, a));
}

// Rows rendered per call of the engine: whole engine tiles, at least 32 of them per call (the
// CLI's blocks' share of work, so threads stay busy), between which Ctrl-C is looked at.
int band_rows(long long width) {
    const long long across = (width + kFastTile - 1) / kFastTile;
    return int(kFastTile * std::max<long long>(1, (32 + across - 1) / across));
}

py::array_t<float> render_py(const PyModel& m, const py::object& width, const py::object& height,
                             const py::object& origin, const py::object& scale, const py::object& seed,
                             const py::object& layer, const py::object& turbulence, const py::object& filter,
                             const py::object& threads, const py::object& aov, const py::object& bump_scale) {
    const Model& model = *m.model;
    RenderOptions o;
    o.size = int_text(width, "width") + "x" + int_text(height, "height");
    o.origin = origin_text(origin);
    o.scale = float_arg(scale, "scale");
    o.seed = seed.is_none() ? -1 : int_arg(seed, "seed");
    if (!py::isinstance<py::str>(layer)) throw py::type_error("layer must be a str");
    if (!py::isinstance<py::str>(filter)) throw py::type_error("filter must be a str");
    o.layer = layer.cast<std::string>(), o.filter = filter.cast<std::string>();
    o.turbulence = float_arg(turbulence, "turbulence");
    o.threads = int(std::clamp<long long>(int_arg(threads, "threads"), INT_MIN, INT_MAX));
    o.bump_scale = float_arg(bump_scale, "bump_scale");
    ViewRequest request;
    AovRequest a;
    std::string error;
    if (!view_request(o, request, error)) raise_value(error);
    const std::vector<std::string> names = render_channels(model, o, aov, a);
    View view;
    {
        py::gil_scoped_release release;
        view = m.view_for(request, a);
    }
    const long long w = request.width, h = request.height;
    const int channels = int(names.size()), planes = int(view_channels(model, view));
    py::array_t<float> out({py::ssize_t(h), py::ssize_t(w), py::ssize_t(channels)});
    float* dst = out.mutable_data();
    const int band = band_rows(w);
    bool interrupted = false;
    {
        py::gil_scoped_release release;
        tbb::task_arena arena(thread_count(o.threads));
        std::vector<float> engine;  // the engine's planes, where the image's channels differ
        for (long long y0 = 0; y0 < h && !interrupted; y0 += band) {
            const int rows = int(std::min<long long>(band, h - y0));
            float* rows_out = dst + size_t(y0) * size_t(w) * size_t(channels);
            const size_t count = size_t(w) * size_t(rows);
            if (!planes_are_channels(a)) engine.resize(count * size_t(planes));
            float* target = planes_are_channels(a) ? rows_out : engine.data();
            arena.execute([&] { render_fast(model, view, 0, y0, int(w), rows, target, kFastTile); });
            if (!planes_are_channels(a)) compose(model, view, a, engine.data(), count, channels, rows_out);
            if (y0 + rows < h) {
                py::gil_scoped_acquire acquire;
                interrupted = PyErr_CheckSignals() != 0;
            }
        }
    }
    if (interrupted) throw py::error_already_set();
    return out;
}

// Points: N x 2 doubles, finite and within reach; footprints: N x 2 (or 2, for all) floats.
py::object sample_py(const PyModel& m, const py::object& points, const py::object& footprints, bool gradient,
                     const py::object& seed, const py::object& layer, const py::object& turbulence,
                     const py::object& threads) {
    const Model& model = *m.model;
    RenderOptions o;
    o.seed = seed.is_none() ? -1 : int_arg(seed, "seed");
    if (!py::isinstance<py::str>(layer)) throw py::type_error("layer must be a str");
    o.layer = layer.cast<std::string>();
    o.turbulence = float_arg(turbulence, "turbulence");
    const long long t = int_arg(threads, "threads");
    ViewRequest request;
    std::string error;
    if (!layer_option(o.layer, request.layer, error) || !turbulence_option(o.turbulence, error) ||
        !seed_option(o.seed, error) || !threads_option(t, error))
        raise_value(error);
    request.turbulence = o.turbulence, request.seed = o.seed;

    using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
    Doubles xy = Doubles::ensure(points);
    if (!xy || xy.ndim() != 2 || xy.shape(1) != 2) {
        PyErr_Clear();
        raise_value("points must be an N x 2 array of texture positions (x, y)");
    }
    const size_t n = size_t(xy.shape(0));
    const double* p = xy.data();
    for (size_t i = 0; i < n; ++i) {
        const double x = p[2 * i], y = p[2 * i + 1];
        if (!std::isfinite(x) || !std::isfinite(y)) raise_value("points[" + std::to_string(i) + "] is not finite");
        if (std::fabs(x) > kMaxTextureCoordinate || std::fabs(y) > kMaxTextureCoordinate)
            raise_value("points[" + std::to_string(i) + "] is beyond 1e9 texture units");
    }
    std::vector<Footprint> fps;
    if (!footprints.is_none()) {
        Doubles f = Doubles::ensure(footprints);
        if (f && f.ndim() == 1 && f.shape(0) == 2)
            f = Doubles::ensure(py::module_::import("numpy").attr("broadcast_to")(f, py::make_tuple(n, 2)));
        if (!f || f.ndim() != 2 || f.shape(0) != xy.shape(0) || f.shape(1) != 2) {
            PyErr_Clear();
            raise_value("footprints must be None, a pair (x, y) or an N x 2 array, N the points'");
        }
        fps.resize(n);
        const double* q = f.data();
        for (size_t i = 0; i < n; ++i) {
            const double fx = q[2 * i], fy = q[2 * i + 1];
            if (!(fx >= 0.0 && fy >= 0.0 && fx <= kMaxTextureCoordinate && fy <= kMaxTextureCoordinate))
                raise_value("footprints[" + std::to_string(i) + "] is not two finite widths in 0..1e9");
            fps[i] = {float(fx), float(fy)};
        }
    }
    const std::shared_ptr<const Points> evaluator = m.points_for(view_params(model, request));
    const uint32_t nc = model.output_channels();
    py::array_t<float> values({py::ssize_t(n), py::ssize_t(nc)});
    py::array_t<float> heights;
    static_assert(sizeof(HeightSample) == 3 * sizeof(float), "a HeightSample is 3 floats, as a numpy row of 3");
    if (gradient) heights = py::array_t<float>({py::ssize_t(n), py::ssize_t(3)});
    float* out = values.mutable_data();
    HeightSample* hs = gradient ? reinterpret_cast<HeightSample*>(heights.mutable_data()) : nullptr;
    bool interrupted = false;
    {
        py::gil_scoped_release release;
        constexpr size_t kBatch = 4096;  // as `lrpnoise bench --engine points`
        constexpr size_t kRound = 256;   // batches between two looks at Ctrl-C (about 0.2 s)
        const size_t batches = (n + kBatch - 1) / kBatch;
        tbb::task_arena arena(thread_count(int(t)));
        for (size_t b0 = 0; b0 < batches && !interrupted; b0 += kRound) {
            arena.execute([&] {
                tbb::parallel_for(b0, std::min(batches, b0 + kRound), [&](size_t b) {
                    const size_t i = b * kBatch, k = std::min(kBatch, n - i);
                    evaluator->evaluator->evaluate(k, p + 2 * i, fps.empty() ? nullptr : &fps[i], out + i * nc,
                                                   hs ? hs + i : nullptr);
                });
            });
            if (b0 + kRound < batches) {
                py::gil_scoped_acquire acquire;
                interrupted = PyErr_CheckSignals() != 0;
            }
        }
    }
    if (interrupted) throw py::error_already_set();
    if (!gradient) return std::move(values);
    return py::make_tuple(values, heights);
}

// ---- trace

#ifdef LRP_HAVE_TRACE
// The keyword of a table row: the option's name with '_' for '-'.
std::string keyword(const char* option) {
    std::string k = option;
    std::replace(k.begin(), k.end(), '-', '_');
    return k;
}

// aov= (a name or a sequence of names) as the command's --aov text, comma-separated.
std::string aov_text(const py::handle& aov) {
    std::string text;
    for (const std::string& a : aov_list(aov)) text += (text.empty() ? "" : ",") + a;
    return text;
}

// The request of trace()'s arguments: every row of the table (trace/trace_request.h) but the
// size, which is width and height, by its keyword; anything else is a TypeError.
trace::TraceRequest trace_request(const py::object& width, const py::object& height, const py::kwargs& kw) {
    trace::TraceRequest r;
    r.size = int_text(width, "width") + "x" + int_text(height, "height");
    std::set<std::string> known;
    for (const trace::TraceOptionRow& row : trace::trace_option_table()) {
        const std::string name = keyword(row.name);
        if (name == "size") continue;
        known.insert(name);
        if (!kw.contains(name.c_str())) continue;
        const py::handle v = kw[name.c_str()];
        if (name == "aov") {
            r.aov = aov_text(v);
        } else if (row.text) {
            if (name == "out_colorspace" && v.is_none()) continue;
            if (!py::isinstance<py::str>(v)) throw py::type_error(name + " must be a str");
            r.*row.text = v.cast<std::string>();
        } else if (row.integer) {
            r.*row.integer = name == "seed" && v.is_none() ? -1 : int_arg(v, name.c_str());
        } else {
            r.*row.number = float_arg(v, name.c_str());
        }
    }
    for (const auto& item : kw) {
        const std::string k = py::str(item.first);
        if (!known.count(k)) throw py::type_error("trace() got an unexpected keyword argument '" + k + "'");
    }
    return r;
}
#endif

py::array_t<float> trace_py(const PyModel& m, const py::object& width, const py::object& height, const py::object& mesh,
                            const py::object& frame, const py::kwargs& kw) {
#ifndef LRP_HAVE_TRACE
    (void)m, (void)width, (void)height, (void)mesh, (void)frame, (void)kw;
    PyErr_SetString(PyExc_RuntimeError, "this lrpnoise was built without the Embree renderer (LRP_BUILD_TRACE)");
    throw py::error_already_set();
#else
    const trace::TraceRequest r = trace_request(width, height, kw);
    const std::string mesh_path = mesh.is_none() ? std::string() : path_arg(mesh);
    trace::TraceOptions o;
    trace::Shape shape;
    std::string error;
    if (!trace::trace_options(r, !mesh_path.empty(), o, shape, error)) raise_value(error);
    const long long f = int_arg(frame, "frame");
    if (f < 1 || f > o.frames)
        raise_value("frame must be in 1.." + std::to_string(o.frames) + " (the turntable's frames)");
    ColourSpaces spaces;
    if (!spaces.load(error)) raise_os(error);
    const std::string out_cs = r.out_colorspace.empty() ? spaces.scene_linear() : r.out_colorspace;
    if (!spaces.has(out_cs))
        raise_value("--out-colorspace \"" + out_cs + "\" is not in the OCIO config " + spaces.config_path());
    // A mesh that cannot be opened is the file's fault (OSError); one that cannot be read, its
    // contents' (ValueError).
    if (!mesh_path.empty() && ::access(mesh_path.c_str(), R_OK) != 0) raise_os(mesh_path + ": " + std::strerror(errno));
    std::unique_ptr<trace::Mesh> loaded;
    trace::TraceJob job;
    bool ok = true;
    {
        py::gil_scoped_release release;
        if (!mesh_path.empty()) {
            loaded = std::make_unique<trace::Mesh>();
            ok = trace::load_mesh_isolated(mesh_path, *loaded, error);
        }
    }
    if (!ok) raise_value(error);
    const int threads = thread_count(int(r.threads));
    tbb::task_arena arena(threads);
    {
        py::gil_scoped_release release;
        arena.execute([&] { ok = job.prepare(r, *m.model, std::move(loaded), mesh_path, error); });
    }
    if (!ok) raise_value(error);
    const trace::Mesh& mm = job.mesh();
    if (mm.skipped_nonfinite || mm.skipped_degenerate) {
        const std::string warning = printable(job.mesh_name()) + ": skipped " + std::to_string(mm.skipped_nonfinite) +
                                    " triangles with a NaN or infinite vertex and " +
                                    std::to_string(mm.skipped_degenerate) + " degenerate ones";
        if (PyErr_WarnEx(PyExc_UserWarning, warning.c_str(), 1) < 0) throw py::error_already_set();
    }
    const int channels = int(job.channel_names().size());
    py::array_t<float> out({py::ssize_t(o.height), py::ssize_t(o.width), py::ssize_t(channels)});
    float* dst = out.mutable_data();
    // Bands of 64 rows, as the command's EXR tiles; Ctrl-C is looked at between them.
    constexpr int kBand = 64;
    bool interrupted = false;
    {
        py::gil_scoped_release release;
        std::vector<float> pixels;
        for (int y0 = 0; y0 < o.height && ok && !interrupted; y0 += kBand) {
            const int rows = std::min(kBand, o.height - y0);
            const size_t count = size_t(rows) * size_t(o.width);
            arena.execute([&] { ok = job.trace_band(int(f), y0, rows, pixels, nullptr, nullptr, {}, error); });
            for (const int at : job.colour_channels())
                ok = ok && spaces.convert(pixels.data() + at, count, channels, 3, spaces.scene_linear(), out_cs, error);
            if (!ok) break;
            std::memcpy(dst + size_t(y0) * size_t(o.width) * size_t(channels), pixels.data(),
                        count * size_t(channels) * sizeof(float));
            py::gil_scoped_acquire acquire;
            interrupted = PyErr_CheckSignals() != 0;
        }
    }
    if (interrupted) throw py::error_already_set();
    if (!ok) raise_value(error);
    return out;
#endif
}

py::list trace_channel_names_py(const PyModel&, const py::object& aov) {
#ifndef LRP_HAVE_TRACE
    (void)aov;
    PyErr_SetString(PyExc_RuntimeError, "this lrpnoise was built without the Embree renderer (LRP_BUILD_TRACE)");
    throw py::error_already_set();
#else
    trace::TraceRequest r;
    r.aov = aov_text(aov);
    trace::TraceOptions o;
    trace::Shape shape;
    std::string error;
    if (!trace::trace_options(r, false, o, shape, error)) raise_value(error);
    return py::cast(trace::trace_channel_names(o));
#endif
}

std::string repr_py(const PyModel& m) {
    const Model& model = *m.model;
    std::string names;
    for (const std::string& n : model.output_names()) names += (names.empty() ? "" : ", ") + n;
    char kb[32];
    std::snprintf(kb, sizeof kb, "%.1f", double(m.bytes) / 1024.0);
    return "<lrpnoise.Model " + (model.source.empty() ? std::string("-") : printable(model.source)) + " " +
           std::to_string(model.input_width) + "x" + std::to_string(model.input_height) + ", " +
           (model.palette.present() ? std::to_string(model.palette.size()) + " colours" : std::string("grey")) + " (" +
           names + "), " + kb + " KB>";
}

}  // namespace

}  // namespace lrp::python

PYBIND11_MODULE(_lrpnoise, m) {
    using namespace lrp::python;
    namespace lp = lrp::python;
    m.doc() = "lrpnoise: Local Random-Phase noise by example (Gilet et al. 2014), from Python.";
    // Each docstring starts with its Python signature: pybind11's own would show the py::object
    // parameters (the binding converts them itself, for the library's messages) as "object".
    py::options options;
    options.disable_function_signatures();
    m.attr("__version__") = LRP_VERSION;

    // LRP_ISA forces the kernels' path, as for the command; a bad value keeps the best path.
    std::string isa_error;
    if (!lrp::apply_isa_environment(isa_error) &&
        PyErr_WarnEx(PyExc_RuntimeWarning, ("lrpnoise: " + isa_error).c_str(), 1) < 0)
        throw py::error_already_set();

    py::class_<PyModel> model(m, "Model", R"doc(
A spectral model of an example texture (a `.lrp` file): immutable, safe to share between threads.

Make one with lrpnoise.analyze() or Model.read(); render it with render(), evaluate it at any
points with sample().)doc");
    model.attr("__module__") = "lrpnoise";
    model
        .def_static("read", &read_py, py::arg("path"), R"doc(
read(path) -> Model

Reads a model file (.lrp). Raises OSError when the file is missing or unreadable, ValueError when
it is not a valid model (truncated, corrupt, another version), with lrpnoise's message.)doc")
        .def("write", &write_py, py::arg("path"), R"doc(
write(path) -> None

Writes the model to `path` (.lrp) under a temporary name, then renames it: `path` holds the old
file or the whole new one. Raises OSError (missing folder, a folder, a device or FIFO).)doc")
        .def("info", &info_py, R"doc(
info() -> dict

Every figure `lrpnoise info` prints, as a dict: file (None for a model from analyze()), kb,
source, input_width, input_height, cosines (J), strata_asked (L), welch_block, table_size,
delta_scale, seed (the default render seed), palette (None for a grey model; else colours with
colour D_k, variation V_k, share, v_min, v_max, index_value; thresholds; coordinate_knots),
channels (name, mean, variance, std, cosines, histogram, structure, strata with delta, count
J_S, bins, effective_bins, energy, share_percent) and turbulence.)doc")
        .def_property_readonly(
            "channels", [](const PyModel& self) { return py::tuple(py::cast(self.model->output_names())); },
            "The names of the channels render() and sample() return: ('Y',) or ('R', 'G', 'B').")
        .def_property_readonly("palette", &palette_py,
                               "The palette's colours D_k, K x 3 float32 scene-linear RGB by luminance (0 x 3 for a "
                               "grey model); info()['palette'] has the rest.")
        .def_property_readonly(
            "seed", [](const PyModel& self) { return self.model->seed; }, "The default render seed.")
        .def_property_readonly(
            "identity", [](const PyModel& self) { return lrp::model_identity(*self.model); },
            "The model's identity (CRC-32 of its encoding, 8 hex digits): equal identities render alike.")
        .def("channel_names", &channel_names_py, py::arg("aov") = py::tuple(), R"doc(
channel_names(aov=()) -> list[str]

The channels render(aov=aov) returns, in order: the model's, then height, gradient.X,
gradient.Y, N.X, N.Y, N.Z for the AOVs asked for.)doc")
        .def("render", &render_py, py::arg("width"), py::arg("height"), py::kw_only(),
             py::arg("origin") = py::make_tuple(0, 0), py::arg("scale") = 1.0, py::arg("seed") = py::none(),
             py::arg("layer") = "all", py::arg("turbulence") = 0.0, py::arg("filter") = "box", py::arg("threads") = 0,
             py::arg("aov") = py::tuple(), py::arg("bump_scale") = 1.0, R"doc(
render(width, height, *, origin=(0, 0), scale=1.0, seed=None, layer="all", turbulence=0,
       filter="box", threads=0, aov=(), bump_scale=1.0) -> numpy.ndarray

Renders a width x height region with the fast engine into a new float32 array of shape
(height, width, C), C = len(channel_names(aov)): the same bits as `lrpnoise render` writes into
its EXR for the same options. Pixel (i, j) (column i, row j) is the texture at
origin + (i + 0.5, j + 0.5) * scale, in texture units (1 unit = 1 example pixel, y down).

  origin      (x, y) of the region's top-left corner, texture units
  scale       texture units per pixel (> 0)
  seed        0..4294967295; None: the model's default seed
  layer       "noise", "structure", "structure+shift" or "all" (the texture)
  turbulence  sigma in texture units (0: off): the structure read at x + sigma n_T(x)
  filter      "box": each pixel filtered over its footprint (anti-aliased when scale > 1);
              "none": point samples
  threads     worker threads (0: all cores); the GIL is released while it renders
  aov         any of "height", "gradient", "normal": extra channels after the colours
              (channel_names(aov) names them); the normal is tangent-space, OpenGL convention:
              normalize(-S dh/dx, S dh/dy, 1) with S = bump_scale (height units per texture unit)

Raises ValueError with lrpnoise's message (it names the command's option, e.g. --size) for a
zero or too large side, a bad origin, scale, seed, layer, turbulence, filter, thread count,
AOV or bump scale; MemoryError when the array cannot be allocated. Ctrl-C stops a long render
between bands (KeyboardInterrupt).)doc")
        .def("sample", &sample_py, py::arg("points"), py::arg("footprints") = py::none(),
             py::arg("gradient").noconvert() = false, py::kw_only(), py::arg("seed") = py::none(),
             py::arg("layer") = "all", py::arg("turbulence") = 0.0, py::arg("threads") = 0, R"doc(
sample(points, footprints=None, gradient=False, *, seed=None, layer="all", turbulence=0,
       threads=0) -> numpy.ndarray | tuple[numpy.ndarray, numpy.ndarray]

Evaluates the texture at N points in any order (the point evaluator, lrp::PointEvaluator), e.g.
a point cloud's texture coordinates or a ray tracer's hits.

  points      N x 2 array of texture positions (x, y); finite, |x|, |y| <= 1e9
  footprints  None (no filter), or per point (N x 2) or for all (a pair) the filter's widths
              per axis beyond the example's own pixel: pixel_footprint(scale) for a pixel of
              `scale` texture units, as render(filter="box") uses
  gradient    also return the height (the value of a grey model, the palette index of a colour
              model) and its gradient per texture unit, N x 3: (h, dh/dx, dh/dy)

Returns values, N x C float32 (C = len(channels)), or (values, heights) with gradient=True. At
pixel centres it agrees with render() within 1e-4 of the texture's standard deviation. Raises
ValueError for a bad shape, a NaN or out-of-reach point, a bad footprint, seed, layer,
turbulence or thread count. The GIL is released while it evaluates.)doc")
        .def("trace", &trace_py, py::arg("width"), py::arg("height"), py::arg("mesh") = py::none(), py::kw_only(),
             py::arg("frame") = 1, R"doc(
trace(width, height, mesh=None, *, frame=1, shape="sphere", spp=16, threads=0, seed=None,
      mapping="uv", texture_scale=0, filter="box", bump=0, projection="perspective",
      camera_distance=0, fov=30, elevation=20, azimuth=30, ortho_height=0, turntable=0,
      orbit="object", material="lambert", roughness=0.4, light_intensity=3, light_angle=3,
      light_elevation=45, light_azimuth=-40, environment="sky", environment_intensity=0.35,
      aov=(), out_colorspace=None) -> numpy.ndarray

Ray traces frame `frame` of the textured mesh (a path: OBJ, PLY, glTF 2, FBX, Collada; None:
the built-in `shape`) with Embree, as `lrpnoise trace` does: a float32 array of shape
(height, width, C), C = len(trace_channel_names(aov)), with the same bits as the command's EXR
for the same options. Every keyword is the command's option of the same name ('_' for '-';
docs/trace.md): seed None is the model's, texture_scale / camera_distance / ortho_height 0 are
automatic, turntable 0 is a still (else `frame` is one of its 1..turntable frames),
out_colorspace None is scene_linear. The mesh is read in a child process, as the command
reads it.

Raises TypeError for an unknown keyword, ValueError with lrpnoise's message (naming the
command's option) for a bad value or a mesh that cannot be used, OSError for a mesh that
cannot be opened, RuntimeError where this build has no Embree renderer. The GIL is released
while it traces; Ctrl-C stops it between bands of 64 rows.)doc")
        .def("trace_channel_names", &trace_channel_names_py, py::arg("aov") = py::tuple(), R"doc(
trace_channel_names(aov=()) -> list[str]

The channels trace(aov=aov) returns, in order: R, G, B, A, then the AOVs asked for (albedo,
normal, depth, uv, height; docs/trace.md).)doc")
        .def("__repr__", &repr_py);

    m.def("analyze", &analyze_py, py::arg("image"), py::kw_only(), py::arg("cosines") = 50, py::arg("strata") = 4,
          py::arg("structure") = "auto", py::arg("colors") = 5, py::arg("grey").noconvert() = false,
          py::arg("in_colorspace") = py::none(), py::arg("seed") = 0, py::arg("histogram") = "auto",
          py::arg("max_kb") = 256.0, R"doc(
analyze(image, *, cosines=50, strata=4, structure="auto", colors=5, grey=False,
        in_colorspace=None, seed=0, histogram="auto", max_kb=256) -> Model

Analyses an example texture into a model, as `lrpnoise analyze` does.

  image          a path (any image OpenImageIO reads), or a numpy array H x W or H x W x C:
                 uint8 / uint16 are sRGB, float16 / float32 / float64 scene-linear (unless
                 in_colorspace says); 1 or 2 channels make a grey model, 3 or more a colour
                 model (alpha and the rest ignored)
  cosines        J, cosines per local noise (1..1024)
  strata         L, number of strata (1..16)
  structure      r, share of the energy whose phases are kept (0..1), or "auto": chosen for
                 the example by rendering candidates and comparing their texture statistics
                 with it (Model.info()["choice"] says what and why)
  colors         K, dominant colours of a colour example (1..16)
  grey           analyse a colour example's luminance only
  in_colorspace  OCIO colourspace of the input (default: the file's metadata, else by type)
  seed           the default render seed stored in the model (0..4294967295)
  histogram      "auto": keep the example's value distribution as far as the spectrum allows
                 (a grey table weakened where the noise carries the example and the whole
                 table would cost spectrum; Model.info()["choice"] says so); True: all of it;
                 False: Gaussian values
  max_kb         the model's size budget in KB: the structure's raster is made coarser (its
                 finest detail left to the random phase) until the model fits

The GIL is released while it analyses. A reduced K is said by a UserWarning. Raises OSError
for a missing or unreadable file (or a broken $OCIO), ValueError for bad options, an
unknown colourspace, an unusable example (too small, constant, NaN pixels), a bad array, with
lrpnoise's messages.)doc");

    m.def(
        "pixel_footprint",
        [](double sx, const py::object& sy) {
            const lrp::Footprint f = lrp::pixel_footprint(sx, sy.is_none() ? sx : sy.cast<double>());
            return py::make_tuple(f.x, f.y);
        },
        py::arg("scale_x"), py::arg("scale_y") = py::none(), R"doc(
pixel_footprint(scale_x, scale_y=None) -> tuple[float, float]

The footprint (filter widths beyond the example's own pixel, texture units) of a pixel of
scale_x by scale_y texture units: what render(filter="box") filters with, for sample().)doc");
    m.def(
        "ocio_config",
        []() {
            lrp::ColourSpaces spaces;
            std::string error;
            if (!spaces.load(error)) lp::raise_os(error);
            return spaces.config_path();
        },
        "ocio_config() -> str\n\nThe OCIO config analyze() converts with: $OCIO, else the one shipped with lrpnoise.");
    m.def(
        "isa", []() { return std::string(lrp::isa_name(lrp::kernel_isa())); },
        "isa() -> str\n\nThe instruction-set path the kernels run: 'avx512', 'avx2' or 'sse2' (LRP_ISA forces one).");
}
