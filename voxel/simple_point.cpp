// SPDX-License-Identifier: MPL-2.0
/// @file simple_point.cpp
/// @brief Bit-parallel T26 / T6 counts for the (26,6) simple-point test.
#include "voxel/simple_point.h"

namespace quadcrust::voxel {

namespace {

constexpr std::uint32_t kAll = (1u << 27) - 1;

constexpr std::uint32_t maskWhere(int axis, int value)
{
    std::uint32_t m = 0;
    for (int b = 0; b < 27; ++b) {
        const int d[3] = {b / 9, (b / 3) % 3, b % 3};
        if (d[axis] == value) m |= 1u << b;
    }
    return m;
}

constexpr std::uint32_t maskN18()
{
    std::uint32_t m = 0;
    for (int b = 0; b < 27; ++b) {
        const int l1 = (b / 9 != 1) + ((b / 3) % 3 != 1) + (b % 3 != 1);
        if (l1 == 1 || l1 == 2) m |= 1u << b;
    }
    return m;
}

constexpr std::uint32_t kNotXLo = kAll & ~maskWhere(0, 0), kNotXHi = kAll & ~maskWhere(0, 2);
constexpr std::uint32_t kNotYLo = kAll & ~maskWhere(1, 0), kNotYHi = kAll & ~maskWhere(1, 2);
constexpr std::uint32_t kNotZLo = kAll & ~maskWhere(2, 0), kNotZHi = kAll & ~maskWhere(2, 2);
constexpr std::uint32_t kN26 = kAll & ~(1u << kCenterBit);
constexpr std::uint32_t kN18 = maskN18();
constexpr std::uint32_t kFaces = (1u << neighbourBit(-1, 0, 0)) | (1u << neighbourBit(1, 0, 0)) |
                                 (1u << neighbourBit(0, -1, 0)) | (1u << neighbourBit(0, 1, 0)) |
                                 (1u << neighbourBit(0, 0, -1)) | (1u << neighbourBit(0, 0, 1));

// The 3×3×3 box dilation (26-neighbours), separable: z, then y, then x.
inline std::uint32_t dilate26(std::uint32_t m)
{
    m |= ((m & kNotZHi) << 1) | ((m & kNotZLo) >> 1);
    m |= ((m & kNotYHi) << 3) | ((m & kNotYLo) >> 3);
    m |= ((m & kNotXHi) << 9) | ((m & kNotXLo) >> 9);
    return m;
}

inline std::uint32_t dilate6(std::uint32_t m)
{
    return m | ((m & kNotZHi) << 1) | ((m & kNotZLo) >> 1) | ((m & kNotYHi) << 3) |
           ((m & kNotYLo) >> 3) | ((m & kNotXHi) << 9) | ((m & kNotXLo) >> 9);
}

inline std::uint32_t lowestBit(std::uint32_t m) { return m & (~m + 1); }

// Dilations are exact neighbourhood unions, masked afterwards, so no path runs through a cell
// outside @p set (in particular not through the centre).
inline std::uint32_t flood26(std::uint32_t seed, std::uint32_t set)
{
    for (;;) {
        const std::uint32_t next = dilate26(seed) & set;
        if (next == seed) return seed;
        seed = next;
    }
}

inline std::uint32_t flood6(std::uint32_t seed, std::uint32_t set)
{
    for (;;) {
        const std::uint32_t next = dilate6(seed) & set;
        if (next == seed) return seed;
        seed = next;
    }
}

} // namespace

int foregroundComponents26(std::uint32_t n27)
{
    std::uint32_t f = n27 & kN26;
    int count = 0;
    while (f) {
        f &= ~flood26(lowestBit(f), f);
        ++count;
    }
    return count;
}

int backgroundComponents6(std::uint32_t n27)
{
    const std::uint32_t b = ~n27 & kN18;
    std::uint32_t seeds = b & kFaces;
    int count = 0;
    while (seeds) {
        seeds &= ~flood6(lowestBit(seeds), b);
        ++count;
    }
    return count;
}

bool isSimple26_6(std::uint32_t n27)
{
    const std::uint32_t b = ~n27 & kN18;
    const std::uint32_t seeds = b & kFaces;
    if (seeds == 0) return false; // interior point: removing it opens a cavity
    const std::uint32_t f = n27 & kN26;
    if (f == 0) return false; // isolated point: removing it deletes a component
    if (flood26(lowestBit(f), f) != f) return false;
    return (seeds & ~flood6(lowestBit(seeds), b)) == 0;
}

} // namespace quadcrust::voxel
