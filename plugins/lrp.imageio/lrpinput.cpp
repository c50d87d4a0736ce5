// SPDX-License-Identifier: BSD-3-Clause
// lrp.imageio: an lrpnoise model read by OpenImageIO as a tiled, MIP-mapped procedural image
// (docs/plugin.md). `model.lrp?RES=WxH&TILE=N&SEED=N&SCALE=S&ORIGIN=X,Y&LAYER=L&TURBULENCE=T&FILTER=F`
// selects the view (the same view, limits and spellings as `lrpnoise render`, src/io/view_spec.h);
// every tile is computed on demand by the fast engine, nothing is stored.
//
// A good guest: every OIIO program loads every plugin on its search path, so loading computes
// and allocates nothing; nothing is printed; no exception crosses into the host (each entry point
// catches and reports through errorfmt); the state a tile read uses is immutable after open(),
// so tiles are computed concurrently without locks.

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include <lrp/lrp.h>

#include "src/core/text.h"
#include "src/io/rest_arguments.h"

OIIO_PLUGIN_NAMESPACE_BEGIN

namespace {

// True if the file starts like a model (the 8-byte magic of docs/model-format.md).
bool has_model_magic(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    char magic[8] = {};
    return in.read(magic, 8) && std::memcmp(magic, "LRPNOISE", 8) == 0;
}

}  // namespace

class LrpInput final : public ImageInput {
  public:
    LrpInput() = default;
    ~LrpInput() override = default;
    const char* format_name() const override { return "lrp"; }
    // Procedural once a view is open. Not before: oiiotool 2.4 asks a fresh reader, and aborts
    // when a procedural input then fails to open (a non-procedural one gets a clean error).
    int supports(string_view feature) const override { return feature == "procedural" && !m_levels.empty(); }
    bool valid_file(const std::string& filename) const override;
    bool open(const std::string& name, ImageSpec& newspec) override;
    bool open(const std::string& name, ImageSpec& newspec, const ImageSpec& config) override {
        return open(name, newspec);
    }
    bool close() override;
    int current_subimage() const override { return 0; }
    int current_miplevel() const override {
        lock_guard guard(*this);
        return m_level;
    }
    bool seek_subimage(int subimage, int miplevel) override;
    ImageSpec spec(int subimage, int miplevel) override;
    ImageSpec spec_dimensions(int subimage, int miplevel) override;
    bool read_native_scanline(int subimage, int miplevel, int y, int z, void* data) override;
    bool read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, void* data) override;
    using ImageInput::read_native_scanlines;
    using ImageInput::read_native_tiles;
    bool read_native_tile(int subimage, int miplevel, int x, int y, int z, void* data) override;
    bool read_native_tiles(int subimage, int miplevel, int xbegin, int xend, int ybegin, int yend, int zbegin, int zend,
                           void* data) override;
    // Channel subsets: all channels computed (they share the work), the subset copied out.
    bool read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, int chbegin, int chend,
                               void* data) override;
    bool read_native_tiles(int subimage, int miplevel, int xbegin, int xend, int ybegin, int yend, int zbegin, int zend,
                           int chbegin, int chend, void* data) override;

  private:
    // One MIP level: its spec and the view that maps its pixels to texture space.
    struct Level {
        ImageSpec spec;
        lrp::View view;
    };
    lrp::Model m_model;
    std::vector<Level> m_levels;
    int m_level = 0;

    bool open_impl(const std::string& name, ImageSpec& newspec);
    bool has_level(int subimage, int miplevel) const {
        return subimage == 0 && miplevel >= 0 && miplevel < int(m_levels.size());
    }
    bool valid_level(int subimage, int miplevel);  // has_level, or an error saying which exist
    // read(), with what it throws reported through errorfmt (never into the host).
    template <class Read>
    bool guarded(const char* what, Read read);
    // A channel subset of what read_all(buffer) reads for all channels (`pixels` of them).
    template <class ReadAll>
    bool read_channels(int subimage, int miplevel, size_t pixels, int chbegin, int chend, void* data, ReadAll read_all);
    // Pixels [x0, x1) x [y0, y1) of a level, row stride `stride` floats; inside the level.
    void compute(int miplevel, int x0, int x1, int y0, int y1, float* out, size_t stride) const;
};

bool LrpInput::valid_file(const std::string& filename) const {
    try {
        return has_model_magic(filename.substr(0, filename.find('?')));
    } catch (...) {
        return false;
    }
}

bool LrpInput::open(const std::string& name, ImageSpec& newspec) {
    try {
        if (open_impl(name, newspec)) return true;
    } catch (const std::exception& e) {
        errorfmt("lrp: {}: {}", lrp::printable(name), lrp::printable(e.what()));
    } catch (...) {
        errorfmt("lrp: {}: unexpected failure", lrp::printable(name));
    }
    close();
    return false;
}

bool LrpInput::open_impl(const std::string& name, ImageSpec& newspec) {
    close();
    std::string path, error;
    // LRP_ISA forces the kernels' path (lrp/engine.h); a wrong one fails the open, never the host.
    if (!lrp::apply_isa_environment(error)) {
        errorfmt("lrp: {}", error);
        return false;
    }
    lrp::PluginView args;
    if (!lrp::parse_plugin_name(name, path, args, error)) {
        errorfmt("lrp: {}", lrp::printable(error));
        return false;
    }
    if (!lrp::read_model(path, m_model, error)) {
        errorfmt("lrp: {}", lrp::printable(error));
        return false;
    }

    const lrp::ViewRequest& request = args.view;
    const std::vector<std::string> names = m_model.output_names();
    // MIP levels down to 1 x 1, each axis halved (rounded down, at least 1) as OIIO's texture
    // system expects. Level L spans the same texture rectangle as level 0, so its pixels are
    // W0 / W_L times wider; each shows the texture filtered over its footprint (eqs. M17, M20),
    // level 0 as `lrpnoise render` with the same FILTER.
    std::vector<std::pair<int, int>> sizes;
    std::vector<lrp::PixelScale> scales;
    for (int w = int(request.width), h = int(request.height);; w = std::max(1, w / 2), h = std::max(1, h / 2)) {
        sizes.push_back({w, h});
        scales.push_back({double(request.width) / double(w), double(request.height) / double(h)});
        if (w == 1 && h == 1) break;
    }
    std::vector<lrp::View> views = lrp::make_views(m_model, request, scales);
    const std::string identity = lrp::model_identity(m_model);
    for (size_t level = 0; level < views.size(); ++level) {
        Level lv;
        ImageSpec& s = lv.spec;
        s = ImageSpec(sizes[level].first, sizes[level].second, int(names.size()), TypeDesc::FLOAT);
        s.tile_width = s.tile_height = int(args.tile);
        s.tile_depth = 1;
        s.channelnames = names;
        s.alpha_channel = -1;
        s.attribute("textureformat", "Plain Texture");
        // The model's values are scene-linear (analysis converts the example; docs/method.md, 14).
        s.attribute("oiio:ColorSpace", "linear");
        s.attribute("lrp:model", Filesystem::filename(path));  // the file name as it is: an attribute, not a message
        s.attribute("lrp:miplevel", int(level));
        lrp::add_view_attributes(s.extra_attribs, m_model, identity, request, views[level].plan.params.seed);
        lv.view = std::move(views[level]);
        m_levels.push_back(std::move(lv));
    }
    m_level = 0;
    m_spec = m_levels[0].spec;
    newspec = m_spec;
    return true;
}

bool LrpInput::close() {
    m_levels.clear();
    m_model = lrp::Model();
    m_level = 0;
    m_spec = ImageSpec();
    return true;
}

template <class Read>
bool LrpInput::guarded(const char* what, Read read) {
    try {
        return read();
    } catch (const std::exception& e) {
        errorfmt("lrp: {}", lrp::printable(e.what()));
    } catch (...) {
        errorfmt("lrp: unexpected failure {}", what);
    }
    return false;
}

bool LrpInput::valid_level(int subimage, int miplevel) {
    if (has_level(subimage, miplevel)) return true;
    errorfmt("lrp: no subimage {} MIP level {} (this image has subimage 0, levels 0..{})", subimage, miplevel,
             int(m_levels.size()) - 1);
    return false;
}

bool LrpInput::seek_subimage(int subimage, int miplevel) {
    try {
        lock_guard guard(*this);
        if (!valid_level(subimage, miplevel)) return false;
        if (miplevel == m_level && !m_levels.empty()) return true;  // OIIO seeks before each read
        m_level = miplevel;
        m_spec = m_levels[size_t(miplevel)].spec;
        return true;
    } catch (...) {
        errorfmt("lrp: out of memory seeking MIP level {}", miplevel);
        return false;
    }
}

ImageSpec LrpInput::spec(int subimage, int miplevel) {
    try {
        if (!has_level(subimage, miplevel)) return ImageSpec();
        return m_levels[size_t(miplevel)].spec;
    } catch (...) {
        return ImageSpec();
    }
}

ImageSpec LrpInput::spec_dimensions(int subimage, int miplevel) {
    try {
        ImageSpec s;
        if (!has_level(subimage, miplevel)) return s;
        s.copy_dimensions(m_levels[size_t(miplevel)].spec);
        return s;
    } catch (...) {
        return ImageSpec();
    }
}

void LrpInput::compute(int miplevel, int x0, int x1, int y0, int y1, float* out, size_t stride) const {
    // In blocks of at most kFastTile^2 pixels: the engine's per-thread scratch stays small
    // whatever the request (a whole 1048576-pixel row, a 4096^2 tile); values do not depend on
    // the blocks.
    const Level& lv = m_levels[size_t(miplevel)];
    const int nc = lv.spec.nchannels, b = lrp::kFastTile;
    for (int y = y0; y < y1; y += b)
        for (int x = x0; x < x1; x += b)
            lrp::render_fast_block(m_model, lv.view, x, y, std::min(b, x1 - x), std::min(b, y1 - y),
                                   out + size_t(y - y0) * stride + size_t(x - x0) * nc, stride);
}

bool LrpInput::read_native_scanline(int subimage, int miplevel, int y, int z, void* data) {
    return read_native_scanlines(subimage, miplevel, y, y + 1, z, data);
}

bool LrpInput::read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, void* data) {
    return guarded("reading scanlines", [&] {
        if (!valid_level(subimage, miplevel)) return false;
        const ImageSpec& s = m_levels[size_t(miplevel)].spec;
        if (ybegin == yend) return true;
        if (ybegin < 0 || yend > s.height || ybegin > yend || z != 0) {
            errorfmt("lrp: scanlines {}..{} outside level {} (height {})", ybegin, yend, miplevel, s.height);
            return false;
        }
        compute(miplevel, 0, s.width, ybegin, yend, static_cast<float*>(data), size_t(s.width) * s.nchannels);
        return true;
    });
}

bool LrpInput::read_native_tile(int subimage, int miplevel, int x, int y, int z, void* data) {
    // One tile is a block of one tile, whole even at the image's edge.
    const bool ok = has_level(subimage, miplevel);
    const int tw = ok ? m_levels[size_t(miplevel)].spec.tile_width : 1;
    const int th = ok ? m_levels[size_t(miplevel)].spec.tile_height : 1;
    return read_native_tiles(subimage, miplevel, x, x + tw, y, y + th, z, z + 1, data);
}

bool LrpInput::read_native_tiles(int subimage, int miplevel, int xbegin, int xend, int ybegin, int yend, int zbegin,
                                 int zend, void* data) {
    return guarded("reading tiles", [&] {
        if (!valid_level(subimage, miplevel)) return false;
        const ImageSpec& s = m_levels[size_t(miplevel)].spec;
        if (xbegin == xend || ybegin == yend) return true;
        // OIIO's contract: a tile-aligned block, packed; its ends either stop at the image's edge
        // or run to the edge's tile boundary (those pixels are 0).
        const int tw = s.tile_width, th = s.tile_height;
        const int xlimit = (s.width + tw - 1) / tw * tw, ylimit = (s.height + th - 1) / th * th;
        if (xbegin < 0 || ybegin < 0 || xend > xlimit || yend > ylimit || xbegin >= xend || ybegin >= yend ||
            xbegin % tw || ybegin % th || (xend % tw && xend != s.width) || (yend % th && yend != s.height) ||
            zbegin != 0 || zend != 1) {
            errorfmt("lrp: tiles [{}, {}) x [{}, {}) are not a tile-aligned block of level {}", xbegin, xend, ybegin,
                     yend, miplevel);
            return false;
        }
        float* out = static_cast<float*>(data);
        const size_t stride = size_t(xend - xbegin) * s.nchannels;
        const int x1 = std::min(xend, s.width), y1 = std::min(yend, s.height);
        if (x1 < xend || y1 < yend) std::fill(out, out + stride * size_t(yend - ybegin), 0.0f);
        compute(miplevel, xbegin, x1, ybegin, y1, out, stride);
        return true;
    });
}

template <class ReadAll>
bool LrpInput::read_channels(int subimage, int miplevel, size_t pixels, int chbegin, int chend, void* data,
                             ReadAll read_all) {
    try {
        if (!valid_level(subimage, miplevel)) return false;
        const int nc = m_levels[size_t(miplevel)].spec.nchannels;
        if (chbegin < 0 || chend > nc || chbegin >= chend) {
            errorfmt("lrp: channels {}..{} outside 0..{}", chbegin, chend, nc);
            return false;
        }
        if (chbegin == 0 && chend == nc) return read_all(data);
        if (pixels == 0) return true;
        std::vector<float> all(pixels * size_t(nc));
        if (!read_all(all.data())) return false;
        float* out = static_cast<float*>(data);
        const int k = chend - chbegin;
        for (size_t i = 0; i < pixels; ++i)
            for (int c = 0; c < k; ++c) out[i * k + c] = all[i * nc + chbegin + c];
        return true;
    } catch (...) {
        errorfmt("lrp: out of memory reading channels {}..{}", chbegin, chend);
    }
    return false;
}

bool LrpInput::read_native_scanlines(int subimage, int miplevel, int ybegin, int yend, int z, int chbegin, int chend,
                                     void* data) {
    const size_t width =
        has_level(subimage, miplevel) ? size_t(m_levels[size_t(miplevel)].spec.width) : 0;  // else reported below
    return read_channels(subimage, miplevel, width * size_t(std::max(yend - ybegin, 0)), chbegin, chend, data,
                         [&](void* all) { return read_native_scanlines(subimage, miplevel, ybegin, yend, z, all); });
}

bool LrpInput::read_native_tiles(int subimage, int miplevel, int xbegin, int xend, int ybegin, int yend, int zbegin,
                                 int zend, int chbegin, int chend, void* data) {
    const size_t pixels = size_t(std::max(xend - xbegin, 0)) * size_t(std::max(yend - ybegin, 0));
    return read_channels(subimage, miplevel, pixels, chbegin, chend, data, [&](void* all) {
        return read_native_tiles(subimage, miplevel, xbegin, xend, ybegin, yend, zbegin, zend, all);
    });
}

OIIO_PLUGIN_NAMESPACE_END

// The plugin's entry points: names prefixed by the format name, as OIIO's loader expects
// (version 25 is OIIO 2.4's; a mismatch makes OIIO skip the plugin silently).
OIIO_PLUGIN_EXPORTS_BEGIN
OIIO_EXPORT int lrp_imageio_version = OIIO_PLUGIN_VERSION;
OIIO_EXPORT const char* lrp_imageio_library_version() { return "lrpnoise " LRP_VERSION; }
OIIO_EXPORT OIIO::ImageInput* lrp_input_imageio_create() {
    try {
        return new OIIO::LrpInput;
    } catch (...) {
        return nullptr;
    }
}
OIIO_EXPORT const char* lrp_input_extensions[] = {"lrp", nullptr};
OIIO_PLUGIN_EXPORTS_END
