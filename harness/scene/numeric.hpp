// Floating-point helpers with results that do not depend on the C library: sine and cosine
// from our own polynomial (libm implementations differ in the last bit), and IEEE binary16
// conversion with round-to-nearest-even.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace asb::scene {

inline constexpr double pi = 3.141592653589793238462643383279502884;

struct SinCos {
    double sin;
    double cos;
};

// sin and cos of `radians` (finite, |radians| < 1e6), accurate to a few ulp, bit-identical
// wherever double arithmetic is IEEE (the scene library is built with -ffp-contract=off).
inline SinCos sin_cos(double radians) {
    // Cody-Waite reduction by pi/2 (fdlibm's split constants).
    constexpr double two_over_pi = 6.36619772367581382433e-01;
    constexpr double pio2_hi = 1.57079632673412561417e+00;
    constexpr double pio2_lo = 6.07710050650619224932e-11;
    const double quadrant_real = std::nearbyint(radians * two_over_pi);
    const double r = (radians - quadrant_real * pio2_hi) - quadrant_real * pio2_lo;
    const double r2 = r * r;
    // Taylor series to degree 17 / 16 on |r| <= pi/4.
    const double s =
        r + r * r2 *
                (-1.0 / 6 +
                 r2 * (1.0 / 120 +
                       r2 * (-1.0 / 5040 +
                             r2 * (1.0 / 362880 +
                                   r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800.0 +
                                                                 r2 * (-1.0 / 1307674368000.0 +
                                                                       r2 * (1.0 / 355687428096000.0))))))));
    const double c =
        1.0 +
        r2 * (-0.5 + r2 * (1.0 / 24 +
                           r2 * (-1.0 / 720 +
                                 r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
                                                           r2 * (1.0 / 479001600 +
                                                                 r2 * (-1.0 / 87178291200.0 +
                                                                       r2 * (1.0 / 20922789888000.0))))))));
    switch (static_cast<int64_t>(quadrant_real) & 3) {
        case 0:
            return {s, c};
        case 1:
            return {c, -s};
        case 2:
            return {-s, -c};
        default:
            return {-c, s};
    }
}

// sin and cos of the angle 2 pi * numerator / denominator, with the quarter turns reduced
// exactly (so multiples of a quarter turn give exact 0 and +-1).
inline SinCos sin_cos_turn(uint64_t numerator, uint64_t denominator) {
    const uint64_t quarters = (4 * (numerator % denominator)) / denominator;
    const uint64_t remainder = (4 * (numerator % denominator)) % denominator;
    const SinCos r = sin_cos(pi / 2 * static_cast<double>(remainder) / static_cast<double>(denominator));
    switch (quarters) {
        case 0:
            return r;
        case 1:
            return {r.cos, -r.sin};
        case 2:
            return {-r.sin, -r.cos};
        default:
            return {-r.cos, r.sin};
    }
}

inline double degrees_to_radians(double degrees) {
    return degrees * (pi / 180.0);
}

// fp32 -> binary16, round to nearest even; overflow gives infinity, NaN stays NaN.
inline uint16_t float_to_half(float value) {
    const uint32_t bits = std::bit_cast<uint32_t>(value);
    const uint32_t sign = (bits >> 16) & 0x8000u;
    const uint32_t exponent = (bits >> 23) & 0xFFu;
    uint32_t mantissa = bits & 0x7FFFFFu;
    if (exponent == 0xFFu)
        return static_cast<uint16_t>(sign | 0x7C00u | (mantissa ? 0x200u | (mantissa >> 13) : 0u));
    const int half_exponent = static_cast<int>(exponent) - 127 + 15;
    if (half_exponent >= 31) return static_cast<uint16_t>(sign | 0x7C00u);
    if (half_exponent <= 0) {
        if (half_exponent < -10) return static_cast<uint16_t>(sign);
        mantissa |= 0x800000u;
        const int shift = 14 - half_exponent;
        uint32_t half_mantissa = mantissa >> shift;
        const uint32_t remainder = mantissa & ((1u << shift) - 1u);
        const uint32_t halfway = 1u << (shift - 1);
        if (remainder > halfway || (remainder == halfway && (half_mantissa & 1u))) ++half_mantissa;
        return static_cast<uint16_t>(sign | half_mantissa);
    }
    uint32_t half = sign | (static_cast<uint32_t>(half_exponent) << 10) | (mantissa >> 13);
    const uint32_t remainder = mantissa & 0x1FFFu;
    if (remainder > 0x1000u || (remainder == 0x1000u && (half & 1u))) ++half;  // may carry into the exponent
    return static_cast<uint16_t>(half);
}

inline float half_to_float(uint16_t half) {
    const uint32_t sign = static_cast<uint32_t>(half & 0x8000u) << 16;
    const uint32_t exponent = (half >> 10) & 0x1Fu;
    const uint32_t mantissa = half & 0x3FFu;
    if (exponent == 0) {
        const float magnitude = static_cast<float>(mantissa) * 0x1.0p-24f;
        return sign ? -magnitude : magnitude;
    }
    if (exponent == 31) return std::bit_cast<float>(sign | 0x7F800000u | (mantissa << 13));
    return std::bit_cast<float>(sign | ((exponent + 112u) << 23) | (mantissa << 13));
}

}  // namespace asb::scene
