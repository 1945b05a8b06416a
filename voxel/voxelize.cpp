// SPDX-License-Identifier: MPL-2.0
/// @file voxelize.cpp
/// @brief The one-call crust pipeline (grid, rasterise, close gaps, count nodes).
#include "voxel/voxelize.h"

#include "io/errors.h"
#include "io/raw_geometry.h"
#include "voxel/node_complex.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace quadcrust::voxel {

namespace {
double secondsSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

GridSpec gridFor(const io::RawGeometry& geom, const VoxelizeOptions& opts)
{
    const BoundingBox box = boundingBox(geom);
    try {
        if (opts.voxelSize > 0) return gridForVoxelSize(box.lo, box.hi, opts.voxelSize);
        if (opts.voxelSize < 0 || !std::isfinite(opts.voxelSize))
            throw InputError("", "voxel size must be positive and finite");
        return gridForResolution(box.lo, box.hi, opts.resolution);
    } catch (const InputError& e) {
        throw InputError(geom.sourcePath, e.detail());
    }
}

double gapWidthFromPercent(const BoundingBox& box, double percent)
{
    if (!std::isfinite(percent) || percent < 0)
        throw InputError("", "gap width percentage must be finite and >= 0, got " + std::to_string(percent));
    return box.diagonal() * percent / 100.0;
}

double autoGapWidth(const io::RawGeometry& geom, double factor)
{
    const std::size_t n = geom.positions.size();
    if (n < 2) return 0;
    const BoundingBox box = boundingBox(geom);
    const double diag = box.diagonal();
    // An infinite diagonal (coordinates near the double range) has no spacing to measure.
    if (!(diag > 0) || !std::isfinite(diag)) return 0;
    // Cell size: the spacing of n points spread over a surface of extent diag.
    const double cell = diag / std::sqrt(double(n));
    auto cellOf = [&](const std::array<double, 3>& p) {
        std::array<std::int64_t, 3> c;
        for (int a = 0; a < 3; ++a) c[a] = std::int64_t(std::floor((p[a] - box.lo[a]) / cell));
        return c;
    };
    auto key = [](const std::array<std::int64_t, 3>& c) {
        return std::uint64_t(c[0]) << 42 ^ std::uint64_t(c[1]) << 21 ^ std::uint64_t(c[2]);
    };
    // === Points sorted by cell: a hash grid as one sorted array
    std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);
    for (std::size_t i = 0; i < n; ++i) sorted[i] = {key(cellOf(geom.positions[i])), std::uint32_t(i)};
    std::sort(sorted.begin(), sorted.end());
    auto range = [&](std::uint64_t k) {
        auto lo = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(k, std::uint32_t(0)));
        auto hi = lo;
        while (hi != sorted.end() && hi->first == k) ++hi;
        return std::make_pair(lo, hi);
    };
    // === Nearest neighbour of every stride-th point, by growing rings of cells
    const std::size_t stride = std::max<std::size_t>(1, n / 20000);
    std::vector<double> dist;
    for (std::size_t i = 0; i < n; i += stride) {
        const auto& p = geom.positions[i];
        const auto c = cellOf(p);
        double best = INFINITY;
        for (int r = 0; r <= 16; ++r) {
            for (int dx = -r; dx <= r; ++dx)
                for (int dy = -r; dy <= r; ++dy)
                    for (int dz = -r; dz <= r; ++dz) {
                        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue; // ring only
                        const auto [lo, hi] = range(key({c[0] + dx, c[1] + dy, c[2] + dz}));
                        for (auto it = lo; it != hi; ++it) {
                            const auto& q = geom.positions[it->second];
                            const double d = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                                       (p[2] - q[2]) * (p[2] - q[2]));
                            if (d > 0 && d < best) best = d;
                        }
                    }
            if (best <= r * cell) break; // every point closer than r cells has been seen
        }
        if (std::isfinite(best)) dist.push_back(best);
    }
    if (dist.empty()) return 0;
    std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
    return factor * dist[dist.size() / 2];
}

// === Memory plan (--memory-budget)

namespace {

/// 8³ block of a cell.
CellCoord blockOf(const CellCoord& c) { return {c[0] >> 3, c[1] >> 3, c[2] >> 3}; }

/// Distinct blocks of @p cells (sorted).
std::vector<CellCoord> blocksOf(const std::vector<CellCoord>& cells, std::vector<CellCoord> more = {})
{
    std::vector<CellCoord> b = std::move(more);
    CellCoord last{std::numeric_limits<std::int32_t>::min(), 0, 0};
    for (const CellCoord& c : cells) {
        const CellCoord k = blockOf(c);
        if (k != last) b.push_back(last = k);
    }
    std::sort(b.begin(), b.end());
    b.erase(std::unique(b.begin(), b.end()), b.end());
    return b;
}

/// 128³ regions (OpenVDB internal nodes of 16³ blocks) holding @p blocks (sorted, distinct).
std::uint64_t regionCount(const std::vector<CellCoord>& blocks)
{
    std::vector<CellCoord> r;
    for (const CellCoord& b : blocks) r.push_back({b[0] >> 4, b[1] >> 4, b[2] >> 4});
    std::sort(r.begin(), r.end());
    return std::uint64_t(std::unique(r.begin(), r.end()) - r.begin());
}

/// Exact number of 8³ blocks holding node cells: nodes are the cells c - δ, δ ∈ {0,1}³
/// (node_complex.h), which leave the block of c only where c lies on a lower block face.
std::uint64_t nodeBlockCount(const std::vector<CellCoord>& a, const std::vector<CellCoord>& b = {})
{
    std::vector<CellCoord> out;
    for (const auto* cells : {&a, &b}) {
        CellCoord current{std::numeric_limits<std::int32_t>::min(), 0, 0};
        unsigned offsets = 0; // bit d: block current - δ(d) is needed
        auto flush = [&] {
            for (unsigned d = 0; d < 8; ++d)
                if (offsets >> d & 1) out.push_back({current[0] - int(d & 1), current[1] - int(d >> 1 & 1), current[2] - int(d >> 2 & 1)});
        };
        for (const CellCoord& c : *cells) {
            const CellCoord k = blockOf(c);
            if (k != current) {
                flush();
                current = k;
                offsets = 0;
            }
            const unsigned zero = unsigned((c[0] & 7) == 0) | unsigned((c[1] & 7) == 0) << 1 | unsigned((c[2] & 7) == 0) << 2;
            for (unsigned d = 0; d < 8; ++d)
                if ((d & ~zero) == 0) offsets |= 1u << d; // every subset of the lower faces c is on
        }
        flush();
    }
    std::sort(out.begin(), out.end());
    return std::uint64_t(std::unique(out.begin(), out.end()) - out.begin());
}

/// Upper bound of the (cell, face) records: per fan triangle the smaller of its cell box and
/// the volume of the triangle swept by a cube of side 2λ (every cell meeting the triangle has
/// its centre within the triangle ⊕ [-λ/2, λ/2]³, so its unit cube lies in triangle ⊕ [-λ, λ]³,
/// whose volume is 2A|n|₁λ + 4λ²(extent_x + extent_y + extent_z) + 8λ³).
struct FaceBounds {
    std::uint64_t pairs = 0; ///< upper bound of the (cell, face) records
    double planeCells = 0;   ///< Σ A|n|₁/λ²: the cells planes of the faces' area cross on average
};

FaceBounds faceBounds(const io::RawGeometry& g, const GridSpec& grid)
{
    const double inv = 1.0 / grid.voxelSize;
    auto gridPoint = [&](std::uint32_t v) {
        std::array<double, 3> p;
        for (int a = 0; a < 3; ++a) p[a] = (g.positions[v][a] - grid.origin[a]) * inv;
        return p;
    };
    double total = 0, plane = 0;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t d = g.faceDegree(f);
        if (d == 0) continue;
        const std::uint32_t* idx = g.faceBegin(f);
        for (std::uint32_t i = 1; i + 1 < std::max<std::uint32_t>(d, 3); ++i) {
            const auto a = gridPoint(idx[0]), b = gridPoint(idx[std::min(i, d - 1)]), c = gridPoint(idx[std::min(i + 1, d - 1)]);
            double box = 1, ext = 0;
            for (int k = 0; k < 3; ++k) {
                const double lo = std::min({a[k], b[k], c[k]}), hi = std::max({a[k], b[k], c[k]});
                box *= std::floor(hi) - std::ceil(lo) + 2; // closed cubes: up to one more cell per side
                ext += hi - lo;
            }
            const std::array<double, 3> u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            const double n1 = std::fabs(u[1] * v[2] - u[2] * v[1]) + std::fabs(u[2] * v[0] - u[0] * v[2]) +
                              std::fabs(u[0] * v[1] - u[1] * v[0]); // 2A|n|₁
            total += std::min(box, n1 + 4 * ext + 8);
            plane += n1 / 2;
        }
    }
    return {std::uint64_t(std::ceil(total)), plane};
}

/// Blocks touched by a dilation by γ cells, as a byte map over their bounding box (an upper
/// bound: every block within ⌈γ/8⌉ blocks of a crust block along each axis).
struct DilatedBlocks {
    CellCoord lo{0, 0, 0};
    std::array<std::int64_t, 3> dims{0, 0, 0};
    std::vector<std::uint8_t> on;
    std::uint64_t count = 0;
    bool exact = false; // false: the map would be too large; count is a coarse bound

    DilatedBlocks(const std::vector<CellCoord>& blocks, int gamma)
    {
        if (blocks.empty() || gamma <= 0) return;
        const int r = (gamma + 7) / 8;
        CellCoord hi = blocks[0];
        lo = blocks[0];
        for (const auto& b : blocks)
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], b[a]);
                hi[a] = std::max(hi[a], b[a]);
            }
        std::int64_t volume = 1;
        for (int a = 0; a < 3; ++a) {
            lo[a] -= r;
            dims[a] = std::int64_t(hi[a]) + r - lo[a] + 1;
            volume *= dims[a];
        }
        if (volume > (std::int64_t(1) << 27)) {
            const double side = 2.0 * r + 1;
            count = std::uint64_t(std::min(double(volume), double(blocks.size()) * side * side * side));
            return;
        }
        exact = true;
        on.assign(std::size_t(volume), 0);
        for (const auto& b : blocks) on[index(b)] = 1;
        // === Separable max filter of radius r along x, y, z (running count of set entries).
        std::vector<std::uint8_t> line, out;
        for (int a = 0; a < 3; ++a) {
            const int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
            line.resize(std::size_t(dims[a]));
            out.resize(std::size_t(dims[a]));
            for (std::int64_t i = 0; i < dims[b1]; ++i)
                for (std::int64_t j = 0; j < dims[b2]; ++j) {
                    CellCoord c = lo;
                    c[b1] += std::int32_t(i);
                    c[b2] += std::int32_t(j);
                    for (std::int64_t t = 0; t < dims[a]; ++t) {
                        c[a] = lo[a] + std::int32_t(t);
                        line[std::size_t(t)] = on[index(c)];
                    }
                    int inWindow = 0;
                    for (std::int64_t t = 0; t < std::min<std::int64_t>(r, dims[a]); ++t) inWindow += line[std::size_t(t)];
                    for (std::int64_t t = 0; t < dims[a]; ++t) {
                        if (t + r < dims[a]) inWindow += line[std::size_t(t + r)];
                        if (t - r - 1 >= 0) inWindow -= line[std::size_t(t - r - 1)];
                        out[std::size_t(t)] = inWindow > 0;
                    }
                    for (std::int64_t t = 0; t < dims[a]; ++t) {
                        c[a] = lo[a] + std::int32_t(t);
                        on[index(c)] = out[std::size_t(t)];
                    }
                }
        }
        for (std::uint8_t v : on) count += v;
    }

    std::size_t index(const CellCoord& b) const
    {
        return std::size_t(((b[0] - lo[0]) * dims[1] + (b[1] - lo[1])) * dims[2] + (b[2] - lo[2]));
    }

    /// Dilated blocks meeting the cell box @p box.
    std::uint64_t countIn(const CellBox& box) const
    {
        if (!exact) return count;
        CellCoord a, b;
        for (int k = 0; k < 3; ++k) {
            a[k] = std::max<std::int32_t>(box.lo[k] >> 3, lo[k]);
            b[k] = std::min<std::int32_t>(box.hi[k] >> 3, std::int32_t(lo[k] + dims[k] - 1));
            if (a[k] > b[k]) return 0;
        }
        std::uint64_t n = 0;
        for (std::int32_t x = a[0]; x <= b[0]; ++x)
            for (std::int32_t y = a[1]; y <= b[1]; ++y) {
                const std::size_t row = index({x, y, a[2]});
                for (std::int32_t z = a[2]; z <= b[2]; ++z) n += on[row + std::size_t(z - a[2])];
            }
        return n;
    }
};

CellBox growBox(const CellBox& b, std::int32_t m)
{
    return {{b.lo[0] - m, b.lo[1] - m, b.lo[2] - m}, {b.hi[0] + m, b.hi[1] + m, b.hi[2] + m}};
}

/// Tiles of side @p T over @p world as closeGaps() cuts them; returns the dilated blocks of
/// the min(threads, tiles) fullest grown domains, and the tile count.
std::pair<std::uint64_t, int> concurrentTileBlocks(const DilatedBlocks& dil, const CellBox& world, std::int64_t T,
                                                  int gamma, int threads)
{
    std::vector<std::uint64_t> perTile;
    // closeTile() starts at 2γ + 2 and doubles the margin when taint reaches the interior;
    // plan for one doubling (meshes rarely need more; see MemoryPlan).
    const std::int32_t margin = 2 * (2 * gamma + 2);
    for (std::int64_t x = world.lo[0]; x <= world.hi[0]; x += T)
        for (std::int64_t y = world.lo[1]; y <= world.hi[1]; y += T)
            for (std::int64_t z = world.lo[2]; z <= world.hi[2]; z += T) {
                const CellBox interior{{std::int32_t(x), std::int32_t(y), std::int32_t(z)},
                                       {std::int32_t(std::min<std::int64_t>(x + T - 1, world.hi[0])),
                                        std::int32_t(std::min<std::int64_t>(y + T - 1, world.hi[1])),
                                        std::int32_t(std::min<std::int64_t>(z + T - 1, world.hi[2]))}};
                perTile.push_back(dil.countIn(growBox(interior, margin)));
            }
    const std::size_t k = std::min<std::size_t>(perTile.size(), std::size_t(std::max(1, threads)));
    std::partial_sort(perTile.begin(), perTile.begin() + std::ptrdiff_t(k), perTile.end(), std::greater<>());
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < k; ++i) sum += perTile[i];
    return {sum, int(perTile.size())};
}

} // namespace

MemoryPlan planCrustMemory(const io::RawGeometry& geom, const VoxelizeOptions& opts, int threads)
{
    MemoryPlan plan;
    CrustCounts& n = plan.counts;
    const GridSpec grid = gridFor(geom, opts);
    int gamma = 0;
    try {
        gamma = gammaForWidth(opts.closeGaps, grid.voxelSize);
    } catch (const InputError& e) {
        throw InputError(geom.sourcePath, e.detail());
    }
    n.vertices = geom.positions.size();
    n.faces = geom.faceCount();
    n.faceIndices = geom.faceIndices.size();
    n.vertexNormals = geom.hasNormals();
    n.vertexColors = geom.hasColors();
    n.threads = std::max(1, threads);
    n.nodeNormals = opts.planNodeNormals;
    const std::uint64_t budget = opts.memoryBudget;
    auto finish = [&](const MemoryEstimate& e) {
        MemoryEstimate r = e;
        r.peak = std::max(r.peak, opts.memoryInUse);
        return r;
    };

    // === Before anything big: the input and its fixed-point copy alone must fit.
    {
        const MemoryEstimate e = finish(estimateCrustMemory(n, 0, false));
        if (budget > 0 && e.peak > budget) {
            plan.estimate = e;
            plan.minimumPeak = e.peak;
            plan.lowerBound = true;
            return plan;
        }
    }

    // === A count pass costs a rasterisation: when the faces' area says the crust will be huge,
    // refuse hopeless budgets from a low guess first (a quarter of the cells planes of that area
    // cross, i.e. four layers of surface per cell; only used above 16M cells, where a count
    // pass would itself be heavy).
    const FaceBounds fb = geom.faceCount() > 0 ? faceBounds(geom, grid) : FaceBounds{};
    {
        const double volume = double(grid.dims[0]) * double(grid.dims[1]) * double(grid.dims[2]);
        const double low = std::min(fb.planeCells / 4, volume);
        if (budget > 0 && low > 16e6) {
            CrustCounts guess = n;
            guess.solidCells = std::uint64_t(low);
            guess.solidBlocks = guess.solidCells / 512;
            guess.recordPairs = opts.crust.recordFaces ? guess.solidCells : 0;
            guess.nodes = opts.planNodeNormals ? guess.solidCells : 0;
            guess.nodeBlocks = opts.planNodeNormals ? guess.solidBlocks : 0;
            const MemoryEstimate e = finish(estimateCrustMemory(guess, 0, false));
            if (e.peak > budget) {
                plan.counts = guess;
                plan.estimate = e;
                plan.minimumPeak = e.peak;
                plan.lowerBound = true;
                return plan;
            }
        }
    }

    // === Count pass: the cell set only (no records), its blocks and nodes.
    {
        CrustOptions co = opts.crust;
        co.recordFaces = false;
        co.recordVertices = false;
        co.progress = nullptr;
        const Crust count = Crust::rasterize(geom, grid, co);
        n.solidCells = count.solidCount();
        const std::vector<CellCoord> blocks = blocksOf(count.solidCells());
        n.solidBlocks = blocks.size();
        n.solidRegions = regionCount(blocks);
        n.nodes = opts.planNodeNormals ? countNodes(count) : 0;
        n.nodeBlocks = opts.planNodeNormals ? nodeBlockCount(count.solidCells()) : 0;
        n.recordPairs = opts.crust.recordFaces ? fb.pairs : 0;
        n.recordVertices = opts.crust.recordVertices ? n.vertices : 0;
        n.previewCells = opts.planPreview ? n.solidCells : 0;

        // === Untiled, then tiles from the extent down (the largest fitting one wins)
        const DilatedBlocks dil(blocks, gamma);
        n.dilatedBlocks = dil.count;
        plan.estimate = finish(estimateCrustMemory(n, n.dilatedBlocks, false));
        plan.minimumPeak = plan.estimate.peak;
        plan.fits = budget == 0 || plan.estimate.peak <= budget;
        if (gamma == 0 || n.solidCells == 0) return plan;

        const CellBox world = growBox(count.bounds(), gamma);
        auto evaluate = [&](std::int64_t T) {
            const auto [blocksAtOnce, tiles] = concurrentTileBlocks(dil, world, T, gamma, n.threads);
            return std::make_pair(finish(estimateCrustMemory(n, blocksAtOnce, true)), tiles);
        };
        if (opts.tileSize > 0) {
            const auto [e, tiles] = evaluate(opts.tileSize);
            plan.tileSize = opts.tileSize;
            plan.tiles = tiles;
            plan.estimate = e;
            plan.minimumPeak = e.peak;
            plan.minimumTile = opts.tileSize;
            plan.fits = budget == 0 || e.peak <= budget;
            return plan;
        }
        if (plan.fits) return plan;
        std::int64_t extent = 0;
        for (int a = 0; a < 3; ++a) extent = std::max<std::int64_t>(extent, std::int64_t(world.hi[a]) - world.lo[a] + 1);
        const std::int64_t minTile = std::max<std::int64_t>(32, 4 * std::int64_t(gamma) + 4);
        for (double f : {1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0, 48.0, 64.0}) {
            const std::int64_t T = std::max<std::int64_t>(minTile, std::int64_t(std::ceil(double(extent) / f)));
            const auto [e, tiles] = evaluate(T);
            if (e.peak < plan.minimumPeak) {
                plan.minimumPeak = e.peak;
                plan.minimumTile = T;
            }
            if (e.peak <= budget) {
                plan.tileSize = T;
                plan.tiles = tiles;
                plan.estimate = e;
                plan.fits = true;
                return plan;
            }
            if (T == minTile) break;
        }
    }
    return plan;
}

MemoryEstimate checkNormalsMemory(const Crust& crust, std::uint64_t nodes, CrustCounts& counts)
{
    const std::vector<CellCoord> blocks = blocksOf(crust.solidCells(), blocksOf(crust.bridgeCells()));
    counts.solidBlocks = blocks.size();
    counts.solidRegions = regionCount(blocks);
    counts.bridgeCells = crust.bridgeCount();
    counts.nodes = nodes;
    counts.nodeBlocks = nodeBlockCount(crust.solidCells(), crust.bridgeCells());
    counts.previewCells = counts.previewCells > 0 ? crust.cellCount() : 0;
    CrustCounts after = counts;
    after.dilatedBlocks = 0;
    return estimateCrustMemory(after, 0, false);
}

VoxelizeResult voxelize(const io::RawGeometry& geom, const VoxelizeOptions& opts)
{
    VoxelizeResult res;
    const GridSpec grid = gridFor(geom, opts);
    res.voxelSize = grid.voxelSize;
    res.resolution = std::max({grid.dims[0], grid.dims[1], grid.dims[2]}) - 2;

    // === Memory budget: choose (or check) the tile size before the big allocations
    std::int64_t tileSize = opts.tileSize;
    if (opts.memoryBudget > 0) {
        const int threads = int(std::min<std::size_t>(
            std::size_t(tbb::this_task_arena::max_concurrency()),
            tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
        const MemoryPlan plan = planCrustMemory(geom, opts, threads);
        if (!plan.fits) {
            const std::int64_t tile = opts.tileSize > 0 ? opts.tileSize : plan.minimumTile;
            const std::string how = tile > 0 ? "with --tile-size " + std::to_string(tile) : std::string("untiled");
            throw MemoryBudgetError("the crust build needs " + std::string(plan.lowerBound ? "more than " : "about ") +
                                        std::to_string((plan.minimumPeak + (1 << 20) - 1) >> 20) + " MiB (" + how +
                                        "), more than the budget of " + std::to_string(opts.memoryBudget >> 20) + " MiB",
                                    plan.minimumPeak, tile, plan.lowerBound);
        }
        tileSize = plan.tileSize;
        res.memoryCounts = plan.counts;
        res.memoryEstimate = plan.estimate;
    }

    auto t0 = std::chrono::steady_clock::now();
    CrustOptions copts = opts.crust;
    copts.progress = opts.progress;
    res.crust = Crust::rasterize(geom, grid, copts);
    res.seconds.rasterise = secondsSince(t0);

    if (opts.closeGaps != 0) {
        try {
            CloseGapsOptions gopts;
            gopts.width = opts.closeGaps;
            gopts.tileSize = tileSize;
            gopts.progress = opts.progress;
            res.gaps = closeGaps(res.crust, gopts);
        } catch (const InputError& e) {
            throw InputError(geom.sourcePath, e.detail());
        }
        res.gamma = res.gaps.gamma;
        res.tiles = res.gaps.tiles;
        res.seconds.dilate = res.gaps.dilateSeconds;
        res.seconds.erode = res.gaps.erodeSeconds;
    }
    res.closeGaps = opts.closeGaps;
    res.solidCells = res.crust.solidCount();
    res.bridgeCells = res.crust.bridgeCount();
    if (opts.countNodes) res.nodes = countNodes(res.crust);
    return res;
}

} // namespace quadcrust::voxel
