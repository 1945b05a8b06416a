// SPDX-License-Identifier: MPL-2.0
/// @file simple_point_test.cpp
/// @brief The (26,6) simple-point test against a brute-force definition: the 3×3×3
/// configuration is embedded in empty space, and removing the centre must leave unchanged
/// (a) the number of 26-components of the foreground, (b) the number of 6-components of the
/// background, and (c) the Euler characteristic of the union of closed cubes (so, with (a) and
/// (b), the number of tunnels). Computed by flood fills and by counting the vertices, edges,
/// faces and cubes of the cubical complex — nothing shared with the implementation.
#include "voxel/simple_point.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

using namespace quadcrust::voxel;

namespace {

constexpr int N = 5; // 3×3×3 neighbourhood + one empty layer around it

struct Topology {
    int components = 0, background = 0, euler = 0;
    bool operator==(const Topology& o) const
    {
        return components == o.components && background == o.background && euler == o.euler;
    }
};

int idx(int x, int y, int z) { return (x * N + y) * N + z; }

int countComponents(const std::array<bool, N * N * N>& in, bool value, bool adj26)
{
    std::array<bool, N * N * N> seen{};
    int count = 0;
    std::vector<int> stack;
    for (int s = 0; s < N * N * N; ++s) {
        if (in[s] != value || seen[s]) continue;
        ++count;
        stack.assign(1, s);
        seen[s] = true;
        while (!stack.empty()) {
            const int c = stack.back();
            stack.pop_back();
            const int x = c / (N * N), y = (c / N) % N, z = c % N;
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        const int l1 = std::abs(dx) + std::abs(dy) + std::abs(dz);
                        if (l1 == 0 || (!adj26 && l1 != 1)) continue;
                        const int X = x + dx, Y = y + dy, Z = z + dz;
                        if (X < 0 || Y < 0 || Z < 0 || X >= N || Y >= N || Z >= N) continue;
                        const int n = idx(X, Y, Z);
                        if (in[n] == value && !seen[n]) {
                            seen[n] = true;
                            stack.push_back(n);
                        }
                    }
        }
    }
    return count;
}

// Euler characteristic of the union of closed unit cubes: mark every face of every cube on the
// doubled lattice (a point with k odd coordinates is a k-cell) and sum (-1)^k.
int euler(const std::array<bool, N * N * N>& in)
{
    constexpr int M = 2 * N + 1;
    std::vector<bool> mark(M * M * M, false);
    for (int x = 0; x < N; ++x)
        for (int y = 0; y < N; ++y)
            for (int z = 0; z < N; ++z) {
                if (!in[idx(x, y, z)]) continue;
                for (int i = 0; i <= 2; ++i)
                    for (int j = 0; j <= 2; ++j)
                        for (int k = 0; k <= 2; ++k) mark[((2 * x + i) * M + 2 * y + j) * M + 2 * z + k] = true;
            }
    int chi = 0;
    for (int x = 0; x < M; ++x)
        for (int y = 0; y < M; ++y)
            for (int z = 0; z < M; ++z)
                if (mark[(x * M + y) * M + z]) chi += ((x & 1) + (y & 1) + (z & 1)) % 2 ? -1 : 1;
    return chi;
}

Topology topology(const std::array<bool, N * N * N>& in)
{
    return {countComponents(in, true, true), countComponents(in, false, false), euler(in)};
}

bool bruteSimple(std::uint32_t n27)
{
    std::array<bool, N * N * N> in{};
    for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz)
                in[idx(2 + dx, 2 + dy, 2 + dz)] = (n27 >> neighbourBit(dx, dy, dz)) & 1;
    in[idx(2, 2, 2)] = true;
    const Topology with = topology(in);
    in[idx(2, 2, 2)] = false;
    return with == topology(in);
}

std::uint32_t fromOffsets(std::initializer_list<std::array<int, 3>> offsets)
{
    std::uint32_t m = 0;
    for (const auto& o : offsets) m |= 1u << neighbourBit(o[0], o[1], o[2]);
    return m;
}

} // namespace

TEST(SimplePoint, StructuredCases)
{
    EXPECT_FALSE(isSimple26_6(0)) << "isolated point";
    EXPECT_FALSE(isSimple26_6((1u << 27) - 1)) << "interior point";
    EXPECT_TRUE(isSimple26_6(fromOffsets({{1, 0, 0}}))) << "end of a line";
    EXPECT_TRUE(isSimple26_6(fromOffsets({{1, 1, 1}}))) << "end of a diagonal line";
    EXPECT_FALSE(isSimple26_6(fromOffsets({{1, 0, 0}, {-1, 0, 0}}))) << "inside a line";
    EXPECT_FALSE(isSimple26_6(fromOffsets({{1, 1, 0}, {-1, -1, 0}}))) << "inside a diagonal line";
    // Inside a plane z = 0: removing it punches a tunnel through the sheet.
    std::uint32_t plane = 0;
    for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
            if (dx || dy) plane |= 1u << neighbourBit(dx, dy, 0);
    EXPECT_FALSE(isSimple26_6(plane));
    EXPECT_EQ(backgroundComponents6(plane), 2);
    // On the surface of a half-space z <= 0: simple.
    std::uint32_t half = plane;
    for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) half |= 1u << neighbourBit(dx, dy, -1);
    EXPECT_TRUE(isSimple26_6(half));
    // Two points that only the centre joins.
    EXPECT_EQ(foregroundComponents26(fromOffsets({{1, 1, 1}, {-1, -1, -1}})), 2);
    // Corner neighbours do not connect the background through the 6-topology.
    EXPECT_EQ(backgroundComponents6(fromOffsets({{0, 0, 1}})), 1);
}

TEST(SimplePoint, AgreesWithBruteForceOnRandomNeighbourhoods)
{
    std::mt19937_64 rng(7);
    int simple = 0, total = 0;
    for (int density = 1; density <= 9; ++density) {
        std::bernoulli_distribution on(density / 10.0);
        for (int t = 0; t < 12000; ++t) {
            std::uint32_t m = 0;
            for (int b = 0; b < 27; ++b)
                if (b != kCenterBit && on(rng)) m |= 1u << b;
            const bool fast = isSimple26_6(m);
            ASSERT_EQ(fast, bruteSimple(m)) << "neighbourhood 0x" << std::hex << m;
            simple += fast;
            ++total;
        }
    }
    // Both outcomes must be well represented for the comparison to mean something.
    EXPECT_GT(simple, total / 10);
    EXPECT_LT(simple, total * 9 / 10);
}

TEST(SimplePoint, AgreesWithBruteForceOnAllFaceAndEdgeConfigurations)
{
    // Every subset of the 18-neighbourhood, with the 8 corners all empty and all full:
    // 2 × 2^18 configurations, exhaustive.
    std::vector<int> n18, corners;
    for (int b = 0; b < 27; ++b) {
        if (b == kCenterBit) continue;
        const int l1 = (b / 9 != 1) + ((b / 3) % 3 != 1) + (b % 3 != 1);
        (l1 == 3 ? corners : n18).push_back(b);
    }
    ASSERT_EQ(n18.size(), 18u);
    std::uint32_t cornerMask = 0;
    for (int b : corners) cornerMask |= 1u << b;
    for (std::uint32_t s = 0; s < (1u << 18); ++s) {
        std::uint32_t m = 0;
        for (int i = 0; i < 18; ++i)
            if (s >> i & 1) m |= 1u << n18[i];
        ASSERT_EQ(isSimple26_6(m), bruteSimple(m)) << "0x" << std::hex << m;
        ASSERT_EQ(isSimple26_6(m | cornerMask), bruteSimple(m | cornerMask)) << "0x" << std::hex << (m | cornerMask);
    }
}
