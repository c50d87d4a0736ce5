// SPDX-License-Identifier: BSD-3-Clause
// Golden vectors (tests/ref/README.md): for each committed model, the reference evaluator's
// values, heights and gradients at about 1000 points (every layer; origins up to 1e7; footprints
// of 0, 1, 3, 12 and 40 texture units; turbulence on the model that has it). Written by
// `lrp_golden write DIR`; read by the tests of every engine and mirror.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <lrp/evaluate.h>

namespace lrp::test {

// The committed models, in tests/ref/.
const std::vector<std::string>& golden_models();

struct GoldenPoint {
    Layer layer = Layer::All;
    float footprint = 0;   // on both axes, texture units
    float turbulence = 0;  // sigma, texture units
    double x = 0, y = 0;
    std::vector<float> out;  // model.output_channels() values
    HeightSample height;
};

struct GoldenFile {
    std::string model_id;  // model_identity() of the model the values are of
    uint32_t seed = 0;
    std::vector<GoldenPoint> points;
};

// The points of a model's golden file (positions and view only), deterministic.
std::vector<GoldenPoint> golden_points(const Model& model, int count);

// The reference evaluator at each point; prepared plans cached per (layer, footprint, turbulence).
void evaluate_golden(const Model& model, uint32_t seed, std::vector<GoldenPoint>& points);

// The CSV text of a golden file, and back. Floats in 9 significant digits and coordinates in 17
// (exact round trips). read_golden: false with `error` on a malformed file.
std::string format_golden(const GoldenFile& file, const std::string& model_name);
bool parse_golden(const std::string& text, GoldenFile& file, std::string& error);

// The plan of a point's view (seed, layer, turbulence, footprint), cached.
class PlanCache {
  public:
    explicit PlanCache(const Model& model) : model_(model) {}
    const EvalPlan& get(uint32_t seed, const GoldenPoint& p);

  private:
    const Model& model_;
    std::map<std::tuple<uint32_t, int, float, float>, EvalPlan> plans_;
};

}  // namespace lrp::test
