// SPDX-License-Identifier: BSD-3-Clause
#include "cli/report.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <lrp/engine.h>
#include <lrp/evaluate.h>

#include "src/analysis/welch.h"
#include "src/core/constants.h"
#include "src/io/image_output.h"

namespace lrp::cli {

namespace {

constexpr int kPanel = 256;  // largest panel side
constexpr int kGap = 8;      // between panels
constexpr int kLabel = 18;   // label band above each row
constexpr float kBackground = 0.18f;

// An RGB panel of display-referred values in [0, 1].
struct Panel {
    int w = 0, h = 0;
    std::vector<float> rgb;
    std::string label;
};

// Scene-linear pixels (1 or 3 channels) as a display-referred RGB panel.
bool display_panel(const std::vector<float>& px, int w, int h, int channels, const ColourSpaces& spaces,
                   std::string label, Panel& out, std::string& error) {
    out.w = w, out.h = h, out.label = std::move(label);
    out.rgb.resize(size_t(w) * h * 3);
    for (size_t i = 0; i < size_t(w) * h; ++i)
        for (int c = 0; c < 3; ++c) out.rgb[i * 3 + c] = px[i * channels + (channels >= 3 ? c : 0)];
    if (!spaces.to_display(out.rgb.data(), size_t(w) * h, 3, 3, error)) return false;
    for (float& v : out.rgb) v = std::clamp(v, 0.0f, 1.0f);
    return true;
}

// A panel magnified by an integer factor m (nearest): small swatches stay visible and their
// labels fit.
void magnify(Panel& p, int m) {
    if (m <= 1) return;
    std::vector<float> out(size_t(p.w) * m * p.h * m * 3);
    for (int y = 0; y < p.h * m; ++y)
        for (int x = 0; x < p.w * m; ++x)
            for (int c = 0; c < 3; ++c)
                out[(size_t(y) * p.w * m + x) * 3 + c] = p.rgb[(size_t(y / m) * p.w + x / m) * 3 + c];
    p.w *= m, p.h *= m, p.rgb = std::move(out);
}

// The example box-filtered by an integer factor k, its first 3 channels (or 1).
std::vector<float> downsampled(const Image& im, int k, int channels, int& w, int& h) {
    w = im.width / k, h = im.height / k;
    std::vector<float> out(size_t(w) * h * channels, 0.0f);
    for (int y = 0; y < h * k; ++y)
        for (int x = 0; x < w * k; ++x)
            for (int c = 0; c < channels; ++c)
                out[(size_t(y / k) * w + x / k) * channels + c] += im.at(x, y, c) / float(k * k);
    return out;
}

// A render of w x h pixels of `scale` texture units each, prefiltered (eq. M20).
std::vector<float> render(const Model& model, Layer layer, int w, int h, double scale) {
    View v;
    v.scale_x = v.scale_y = scale;
    v.plan = prepare_eval(model, EvalParams{model.seed, layer, 0.0f, pixel_footprint(scale, scale)});
    std::vector<float> out(size_t(w) * h * model.output_channels());
    render_fast(model, v, 0, 0, w, h, out.data());
    return out;
}

std::vector<float> luminance_of(const std::vector<float>& px, size_t count, int channels) {
    std::vector<float> y(count);
    for (size_t i = 0; i < count; ++i)
        y[i] =
            channels >= 3 ? luminance(px[i * channels], px[i * channels + 1], px[i * channels + 2]) : px[i * channels];
    return y;
}

// The log-PSD of a luminance image (Welch, Hann, blocks of n), DC at the centre, 6 decades below
// the common maximum `top` (log10) to white, scaled up to about kPanel px.
Panel psd_panel(const std::vector<double>& psd, int n, double top, std::string label) {
    Panel p;
    const int k = std::max(1, kPanel / n);
    p.w = p.h = n * k, p.label = std::move(label);
    p.rgb.resize(size_t(p.w) * p.h * 3);
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x) {
            const int fx = (x / k + n / 2) % n, fy = (y / k + n / 2) % n;
            const double v = std::log10(std::max(psd[size_t(fy) * n + fx], 1e-30));
            const float g = float(std::clamp((v - (top - 6.0)) / 6.0, 0.0, 1.0));
            for (int c = 0; c < 3; ++c) p.rgb[(size_t(y) * p.w + x) * 3 + c] = g;
        }
    return p;
}

// Histograms of two luminance images over their common range, 256 bins, each normalised to its
// largest bin: the example's bars red, the render's blue.
Panel histogram_panel(const std::vector<float>& a, const std::vector<float>& b) {
    Panel p;
    p.w = 256, p.h = 160, p.label = "histograms: example (red), render (blue)";
    p.rgb.assign(size_t(p.w) * p.h * 3, 0.08f);
    float lo = a[0], hi = a[0];
    for (float v : a) lo = std::min(lo, v), hi = std::max(hi, v);
    for (float v : b) lo = std::min(lo, v), hi = std::max(hi, v);
    const float span = hi > lo ? hi - lo : 1.0f;
    auto counts = [&](const std::vector<float>& s) {
        std::vector<double> c(256, 0.0);
        for (float v : s) c[size_t(std::clamp(int((v - lo) / span * 256.0f), 0, 255))] += 1;
        const double m = *std::max_element(c.begin(), c.end());
        for (double& x : c) x /= m > 0 ? m : 1.0;
        return c;
    };
    const std::vector<double> ca = counts(a), cb = counts(b);
    for (int x = 0; x < p.w; ++x)
        for (int y = 0; y < p.h; ++y) {
            const double level = double(p.h - y) / p.h;
            float* q = &p.rgb[(size_t(y) * p.w + x) * 3];
            if (ca[size_t(x)] >= level) q[0] = 0.9f;
            if (cb[size_t(x)] >= level) q[2] = 0.9f;
        }
    return p;
}

}  // namespace

bool write_report(const std::string& path, const Image& example, const Model& model, const ColourSpaces& spaces,
                  std::string& error) {
    const int channels = example.channels >= 3 && model.output_channels() == 3 ? 3 : 1;
    const int k = std::max(1, (std::max(example.width, example.height) + kPanel - 1) / kPanel);
    int w, h;
    const std::vector<float> ex = downsampled(example, k, channels, w, h);
    // The example's luminance: the spectra and histograms below, and what a grey model of a colour
    // example is shown beside (a colour model renders RGB).
    const size_t full = size_t(example.width) * example.height;
    const std::vector<float> ey = luminance_of(example.pixels, full, example.channels);
    std::vector<float> ex_shown = ex;
    if (model.output_channels() == 1 && channels == 1 && example.channels >= 3) {
        int w2, h2;
        Image y(example.width, example.height, 1);
        y.pixels = ey;
        ex_shown = downsampled(y, k, 1, w2, h2);
    }
    const int oc = int(model.output_channels());
    std::vector<std::vector<Panel>> rows(3);
    Panel p;
    if (!display_panel(ex_shown, w, h, channels, spaces, "example", p, error)) return false;
    rows[0].push_back(p);
    if (!display_panel(render(model, Layer::All, w, h, k), w, h, oc, spaces, "render, same size", p, error))
        return false;
    rows[0].push_back(p);
    if (!display_panel(render(model, Layer::All, 2 * w, 2 * h, k), 2 * w, 2 * h, oc, spaces, "render, 2x larger", p,
                       error))
        return false;
    rows[0].push_back(p);
    const std::pair<Layer, const char*> layers[] = {{Layer::Structure, "structure"},
                                                    {Layer::StructureShift, "structure + shift"},
                                                    {Layer::Noise, "noise"},
                                                    {Layer::All, "all"}};
    for (const auto& [layer, name] : layers) {
        if (!display_panel(render(model, layer, w, h, k), w, h, oc, spaces, name, p, error)) return false;
        rows[1].push_back(p);
    }
    // Swatches under 128 px are shown magnified.
    const int side = std::max(w, h), m = side < 128 ? (128 + side - 1) / side : 1;
    for (int row = 0; row < 2; ++row)
        for (Panel& q : rows[size_t(row)]) magnify(q, m);
    // Spectra and histograms of the luminance at full resolution (the example's own pixels, a
    // point-sampled render of 2x2 example sizes).
    const int rw = 2 * example.width, rh = 2 * example.height;
    const std::vector<float> r = render(model, Layer::All, rw, rh, 1.0);
    const std::vector<float> ry = luminance_of(r, size_t(rw) * rh, oc);
    int n = 8;
    while (n * 4 <= std::min(example.width, example.height) && n < 128) n *= 2;
    const WelchOptions wo{n, n / 2, true, false};
    const std::vector<double> pe = welch_psd(ey.data(), example.width, example.height, wo);
    const std::vector<double> pr = welch_psd(ry.data(), rw, rh, wo);
    double top = -30;
    for (size_t i = 1; i < pe.size(); ++i) top = std::max(top, std::log10(std::max(pe[i], 1e-30)));
    rows[2].push_back(psd_panel(pe, n, top, "log PSD, example"));
    rows[2].push_back(psd_panel(pr, n, top, "log PSD, render"));
    rows[2].push_back(histogram_panel(ey, ry));
    // 8 x 8 example sides at half the texel scale (filtered, eq. M20), another seed: where a seam,
    // a period or a repeated copy would show.
    rows.emplace_back();
    {
        View v;
        v.scale_x = v.scale_y = 2.0 * k;
        v.plan = prepare_eval(model, EvalParams{model.seed + 1, Layer::All, 0.0f, pixel_footprint(2.0 * k, 2.0 * k)});
        std::vector<float> wide(size_t(4 * w) * 4 * h * model.output_channels());
        render_fast(model, v, 0, 0, 4 * w, 4 * h, wide.data());
        if (!display_panel(wide, 4 * w, 4 * h, oc, spaces, "8 x 8 example sides, at half scale (another seed)", p,
                           error))
            return false;
        rows[3].push_back(p);
    }
    // What --structure auto chose and why, in lines of at most 110 characters, above the panels.
    std::vector<std::string> notes;
    for (std::string rest = model.choice.empty() ? "" : "chosen: " + model.choice; !rest.empty();) {
        size_t cut = rest.size() <= 110 ? rest.size() : rest.rfind(' ', 110);
        if (cut == std::string::npos || cut == 0) cut = std::min<size_t>(110, rest.size());
        notes.push_back(rest.substr(0, cut));
        rest = rest.substr(cut == rest.size() ? cut : cut + 1);
    }

    // The sheet: the notes, then rows of panels under their labels.
    int sheet_w = kGap, sheet_h = kGap + int(notes.size()) * kLabel;
    for (const auto& row : rows) {
        int rw_sum = kGap, rh_max = 0;
        for (const Panel& q : row) rw_sum += q.w + kGap, rh_max = std::max(rh_max, q.h);
        sheet_w = std::max(sheet_w, rw_sum), sheet_h += kLabel + rh_max + kGap;
    }
    OIIO::ImageBuf sheet(OIIO::ImageSpec(sheet_w, sheet_h, 3, OIIO::TypeDesc::FLOAT));
    const float bg[3] = {kBackground, kBackground, kBackground};
    OIIO::ImageBufAlgo::fill(sheet, bg);
    // A font if there is one (Debian: fonts-dejavu-core); the sheet is the same without labels.
    const std::string font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
    const bool labels = std::filesystem::exists(font);
    int y = kGap;
    for (const std::string& line : notes) {
        const float white[3] = {0.9f, 0.9f, 0.9f};
        if (labels) OIIO::ImageBufAlgo::render_text(sheet, kGap, y + kLabel - 5, line, 13, font, white);
        y += kLabel;
    }
    for (const auto& row : rows) {
        int x = kGap, rh_max = 0;
        for (const Panel& q : row) {
            OIIO::ImageBuf tile(OIIO::ImageSpec(q.w, q.h, 3, OIIO::TypeDesc::FLOAT), const_cast<float*>(q.rgb.data()));
            OIIO::ImageBufAlgo::paste(sheet, x, y + kLabel, 0, 0, tile);
            if (labels) {
                const float white[3] = {0.9f, 0.9f, 0.9f};
                OIIO::ImageBufAlgo::render_text(sheet, x, y + kLabel - 5, q.label, 13, font, white);
            }
            x += q.w + kGap, rh_max = std::max(rh_max, q.h);
        }
        y += kLabel + rh_max + kGap;
    }
    sheet.geterror();  // a missing glyph is not an error of the sheet
    std::vector<float> px(size_t(sheet_w) * sheet_h * 3);
    sheet.get_pixels(OIIO::ROI(0, sheet_w, 0, sheet_h, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, px.data());
    // Already display-referred: the preview writer takes the values as they are.
    BandedImageWriter out;
    if (!out.open_preview(path, sheet_w, sheet_h, 3, error)) return false;
    if (!out.write_band(0, sheet_h, px.data(), error)) {
        out.abandon();
        return false;
    }
    return out.finish(error);
}

}  // namespace lrp::cli
