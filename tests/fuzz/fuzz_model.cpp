// SPDX-License-Identifier: BSD-3-Clause
// The model decoder and validator: any bytes either decode into a model that validates, encodes
// back to the same bytes' model and evaluates to finite values with and without a footprint, or
// are refused with a one-sentence reason. Nothing else (a crash, a sanitizer report, a hang, a
// non-finite value) is allowed.
#include <cmath>
#include <cstdint>
#include <string>

#include <zlib.h>

#include <lrp/evaluate.h>
#include <lrp/model.h>

namespace {

void check(bool ok) {
    if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string bytes(reinterpret_cast<const char*>(data), size);
    // The checksum is recomputed over what follows the prologue (docs/model-format.md), so that
    // mutations reach the header's parser and the validator instead of all stopping at the CRC
    // (whose refusal the unit tests cover).
    if (bytes.size() >= 24) {
        const uint32_t crc =
            uint32_t(crc32(0, reinterpret_cast<const Bytef*>(bytes.data() + 24), uInt(bytes.size() - 24)));
        for (int i = 0; i < 4; ++i) bytes[20 + i] = char((crc >> (8 * i)) & 0xff);
    }
    lrp::Model model;
    std::string error;
    if (!lrp::decode_model(bytes, model, error)) {
        check(!error.empty() && error.find('\n') == std::string::npos);
        return 0;
    }
    check(lrp::validate_model(model, error));
    const std::string again = lrp::encode_model(model);
    lrp::Model twice;
    check(lrp::decode_model(again, twice, error));
    check(lrp::encode_model(twice) == again);
    // A validated model is safe to evaluate: every layer, near and far, filtered or not.
    // (A footprint's structure table costs an FFT of the period: one filtered view only.)
    for (lrp::Layer layer : {lrp::Layer::Noise, lrp::Layer::Structure, lrp::Layer::StructureShift, lrp::Layer::All}) {
        for (float footprint : {0.0f, 7.0f}) {
            if (footprint > 0 && layer != lrp::Layer::All) continue;
            lrp::EvalParams params;
            params.seed = uint32_t(size);
            params.layer = layer;
            params.turbulence = layer == lrp::Layer::All ? 2.5f : 0.0f;
            params.footprint = {footprint, footprint};
            const lrp::EvalPlan plan = lrp::prepare_eval(model, params);
            for (double at : {0.25, -13.5, 9.99e8}) {
                float out[4] = {};
                lrp::HeightSample h;
                lrp::evaluate(model, plan, at, -at, out, &h);
                for (uint32_t c = 0; c < model.output_channels(); ++c) check(std::isfinite(out[c]));
                check(std::isfinite(h.height) && std::isfinite(h.dx) && std::isfinite(h.dy));
            }
        }
    }
    return 0;
}
