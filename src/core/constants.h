// SPDX-License-Identifier: BSD-3-Clause
// Numbers used in more than one place of the library, named once.
#pragma once

namespace lrp {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kTwoPi = 6.28318530717958647692f;
constexpr double kPiD = 3.14159265358979323846;
constexpr double kTwoPiD = 6.28318530717958647692;

// Luminance of linear Rec. 709 / sRGB primaries (ITU-R BT.709): the grey model of a colour
// example, the sign of a principal variation, the order of the palette.
// In double; luminance<float> rounds each weight to float once.
constexpr double kLumaR = 0.2126, kLumaG = 0.7152, kLumaB = 0.0722;
template <class T>
inline T luminance(T r, T g, T b) {
    return T(kLumaR) * r + T(kLumaG) * g + T(kLumaB) * b;
}

}  // namespace lrp
