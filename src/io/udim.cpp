// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/udim.h"

#include <algorithm>
#include <cctype>

namespace lrp {

namespace {

// A UDIM number spelled in decimal digits only, in range.
bool udim_number(const std::string& text, int& n) {
    if (text.empty() || text.size() > 4) return false;
    for (char c : text)
        if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    n = std::stoi(text);
    return n >= kFirstUdim && n <= kLastUdim;
}

constexpr const char* kToken = "<UDIM>";

}  // namespace

bool parse_udims(const std::string& text, std::vector<UdimTile>& tiles, std::string& error) {
    tiles.clear();
    std::vector<int> numbers;
    size_t at = 0;
    while (true) {
        const size_t comma = text.find(',', at);
        const std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
        const size_t dash = item.find('-');
        int a = 0, b = 0;
        const bool ok = dash == std::string::npos
                            ? udim_number(item, a) && (b = a, true)
                            : udim_number(item.substr(0, dash), a) && udim_number(item.substr(dash + 1), b) && a <= b;
        if (!ok)
            return error = "--udim \"" + item + "\" is not a UDIM tile (" + std::to_string(kFirstUdim) + ".." +
                           std::to_string(kLastUdim) + ") or a range of them such as 1001-1010",
                   false;
        for (int n = a; n <= b; ++n) numbers.push_back(n);
        if (comma == std::string::npos) break;
        at = comma + 1;
    }
    std::sort(numbers.begin(), numbers.end());
    numbers.erase(std::unique(numbers.begin(), numbers.end()), numbers.end());
    for (int n : numbers) tiles.push_back({n, (n - kFirstUdim) % 10, (n - kFirstUdim) / 10});
    return true;
}

void udim_origin(const UdimTile& tile, long long texels, double scale, double& x, double& y) {
    const double side = double(texels) * scale;  // a tile's side in texture units
    x = double(tile.column) * side;
    y = -double(tile.row) * side;
}

bool udim_path(const std::string& pattern, const UdimTile& tile, std::string& path, std::string& error) {
    const size_t at = pattern.find(kToken);
    if (at == std::string::npos || pattern.find(kToken, at + 1) != std::string::npos)
        return error = pattern + ": with --udim the output must hold <UDIM> once (e.g. brick.<UDIM>.exr)", false;
    path = pattern.substr(0, at) + std::to_string(tile.number) + pattern.substr(at + std::string(kToken).size());
    return true;
}

}  // namespace lrp
