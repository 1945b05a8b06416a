// SPDX-License-Identifier: MPL-2.0
/// @file crust_samples.cpp
/// @brief Surface samples of a crust (see crust_samples.h).
#include "layout/crust_samples.h"

#include "geodesy/detail/closest_point.h"
#include "io/errors.h"
#include "voxel/crust.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

namespace quadcrust::layout {

namespace {

using namespace geodesy; // Vec3 and its operators

/// 63-bit key of a cell: 21 bits per axis (crust cells lie within 2^20 cells of the origin).
std::uint64_t cellKey(const voxel::CellCoord& c)
{
    auto u = [](std::int32_t x) { return std::uint64_t(std::int64_t(x) + (std::int64_t(1) << 20)) & 0x1FFFFF; };
    return u(c[0]) << 42 | u(c[1]) << 21 | u(c[2]);
}

/// Accepted samples in a hash grid of side minDistance, for the "nothing closer" test.
class SpacingGrid {
public:
    explicit SpacingGrid(double r) : mR(r), mR2(r * r) {}
    bool free(const Vec3& p) const
    {
        const auto c = cellOf(p);
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    auto it = mBins.find(cellKey({c[0] + dx, c[1] + dy, c[2] + dz}));
                    if (it == mBins.end()) continue;
                    for (const Vec3& q : it->second)
                        if (dot(p - q, p - q) < mR2) return false;
                }
        return true;
    }
    void add(const Vec3& p) { mBins[cellKey(cellOf(p))].push_back(p); }

private:
    voxel::CellCoord cellOf(const Vec3& p) const
    {
        voxel::CellCoord c{};
        for (int a = 0; a < 3; ++a) c[a] = std::int32_t(std::clamp(std::floor(p[a] / mR), -1.0e6, 1.0e6));
        return c;
    }
    double mR, mR2;
    std::unordered_map<std::uint64_t, std::vector<Vec3>> mBins;
};

/// The point of face @p f of @p geom nearest to @p p (fan triangulation from its first corner).
Vec3 nearestOnFace(const io::RawGeometry& geom, std::size_t f, const Vec3& p)
{
    const std::uint32_t* v = geom.faceBegin(f);
    const std::uint32_t d = geom.faceDegree(f);
    const auto& P = geom.positions;
    if (d == 1) return P[v[0]];
    if (d == 2) return geodesy::detail::closestOnSegment(p, P[v[0]], P[v[1]]);
    Vec3 best = P[v[0]];
    double bestD = std::numeric_limits<double>::infinity();
    for (std::uint32_t k = 1; k + 1 < d; ++k) {
        const Vec3 q = geodesy::detail::closestOnTriangle(p, P[v[0]], P[v[k]], P[v[k + 1]]);
        const double dd = dot(p - q, p - q);
        if (dd < bestD) bestD = dd, best = q;
    }
    return best;
}

/// Every crust cell's point on the surface: solid cells the nearest point of their elements to
/// the centre (held), bridge cells relaxed into the membrane (see sampleCrust()).
struct CellPoints {
    std::vector<voxel::CellCoord> cells;               ///< tree order
    std::unordered_map<std::uint64_t, std::uint32_t> index; ///< cellKey -> position in cells
    std::vector<Vec3> pos, nrm;                        ///< per cell (nrm only with normals)
    std::vector<char> held, hasElement;
    std::vector<std::uint32_t> freeCells;              ///< bridge cells, tree order
    int sweeps = 0;
};

/// @throw InputError naming @p what when the crust has no records or no cells.
CellPoints computeCellPoints(const io::RawGeometry& geom, const voxel::Crust& crust, bool normals,
                             const CrustSampleOptions& opts, const std::string& what)
{
    if (!crust.hasFaceRecords() || !crust.hasVertexRecords())
        throw InputError(geom.sourcePath, what + ": the crust was built without face and vertex records");
    if (crust.cellCount() == 0) throw InputError(geom.sourcePath, what + ": the crust is empty");
    const voxel::GridSpec& grid = crust.grid();
    const double lambda = grid.voxelSize;
    CellPoints cp;
    cp.cells = crust.cells();
    const std::vector<voxel::CellCoord>& cells = cp.cells;
    const std::size_t n = cells.size();
    auto& index = cp.index;
    index.reserve(n * 2);
    for (std::size_t i = 0; i < n; ++i) index.emplace(cellKey(cells[i]), std::uint32_t(i));
    auto& pos = cp.pos;
    auto& nrm = cp.nrm;
    auto& held = cp.held;
    auto& hasElement = cp.hasElement;
    pos.resize(n);
    nrm.assign(normals ? n : 0, Vec3{0, 0, 0});
    held.assign(n, 0);
    hasElement.assign(n, 0);
    // === One candidate per crust cell; solid cells are held, bridge cells relax.
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 centre = grid.center(cells[i]);
        pos[i] = centre;
        const std::int64_t s = crust.solidIndex(cells[i]);
        if (s < 0) continue; // bridge
        held[i] = 1;
        const auto faces = crust.facesInCell(std::size_t(s));
        const auto verts = crust.verticesInCell(std::size_t(s));
        if (!faces.empty()) {
            double bestD = std::numeric_limits<double>::infinity();
            for (std::uint32_t f : faces) {
                const Vec3 q = nearestOnFace(geom, f, centre);
                const double dd = dot(q - centre, q - centre);
                if (dd < bestD) bestD = dd, pos[i] = q;
            }
            hasElement[i] = 1;
        } else if (!verts.empty()) {
            Vec3 sum{0, 0, 0}, ns{0, 0, 0};
            for (std::uint32_t v : verts) {
                sum = sum + geom.positions[v];
                if (normals) ns = ns + Vec3{geom.normals[v][0], geom.normals[v][1], geom.normals[v][2]};
            }
            pos[i] = (1.0 / double(verts.size())) * sum;
            if (normals) nrm[i] = normalized(ns);
            hasElement[i] = 1;
        }
    }

    // === Membrane over the bridge cells: Gauss–Seidel on the 26-neighbourhood mean, solid
    // cells held. Hand-written rather than a sparse solve: a few thousand unknowns whose
    // relaxation converges in well under a second, and whose sweeps are deterministic.
    auto& freeCells = cp.freeCells;
    std::vector<std::uint32_t> nbrStart{0}, nbrs;
    for (std::size_t i = 0; i < n; ++i) {
        if (held[i]) continue;
        freeCells.push_back(std::uint32_t(i));
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    if (!dx && !dy && !dz) continue;
                    const voxel::CellCoord c{cells[i][0] + dx, cells[i][1] + dy, cells[i][2] + dz};
                    auto it = index.find(cellKey(c));
                    if (it != index.end()) nbrs.push_back(it->second);
                }
        nbrStart.push_back(std::uint32_t(nbrs.size()));
    }
    const double tol = opts.membraneTolerance * lambda;
    for (int sweep = 0; sweep < opts.maxMembraneSweeps && !freeCells.empty(); ++sweep) {
        double moved = 0;
        for (std::size_t k = 0; k < freeCells.size(); ++k) {
            const std::uint32_t i = freeCells[k];
            const std::uint32_t b = nbrStart[k], e = nbrStart[k + 1];
            if (b == e) continue;
            Vec3 sum{0, 0, 0}, ns{0, 0, 0};
            for (std::uint32_t j = b; j < e; ++j) {
                sum = sum + pos[nbrs[j]];
                if (normals) ns = ns + nrm[nbrs[j]];
            }
            const Vec3 p = (1.0 / double(e - b)) * sum;
            moved = std::max(moved, norm(p - pos[i]));
            pos[i] = p;
            if (normals && dot(ns, ns) > 0) nrm[i] = normalized(ns);
        }
        cp.sweeps = sweep + 1;
        if (moved < tol) break;
    }

    return cp;
}

} // namespace

CrustSamples sampleCrust(const io::RawGeometry& geom, const voxel::Crust& crust, const CrustSampleOptions& opts)
{
    using namespace geodesy;
    const voxel::GridSpec& grid = crust.grid();
    const double lambda = grid.voxelSize;
    const bool pointInput = geom.faceCount() == 0;
    const bool keepPoints = pointInput && opts.keepInputPoints;
    const bool normals = pointInput && geom.hasNormals();
    CellPoints cp = computeCellPoints(geom, crust, normals, opts, "crust samples");
    const std::size_t n = cp.cells.size();
    const auto& pos = cp.pos;
    const auto& nrm = cp.nrm;
    const auto& hasElement = cp.hasElement;
    CrustSamples out;
    CrustSampleStats& st = out.stats;
    st.membraneSweeps = cp.sweeps;

    // === Acceptance: input points, then solid cells, then bridge cells, nothing closer than r.
    const double r = opts.minDistance > 0 ? opts.minDistance : 0.5 * lambda;
    SpacingGrid accepted(r);
    io::RawGeometry& g = out.points;
    g.sourcePath = geom.sourcePath;
    auto take = [&](const Vec3& p, const Vec3* nn) {
        g.positions.push_back(p);
        if (normals) g.normals.push_back({float((*nn)[0]), float((*nn)[1]), float((*nn)[2])});
        accepted.add(p);
    };
    if (keepPoints) {
        for (std::size_t v = 0; v < geom.vertexCount(); ++v) {
            Vec3 nn{0, 0, 1};
            if (normals) nn = {geom.normals[v][0], geom.normals[v][1], geom.normals[v][2]};
            take(geom.positions[v], &nn);
        }
        st.inputPoints = geom.vertexCount();
    } else {
        for (std::size_t i = 0; i < n; ++i)
            if (hasElement[i] && accepted.free(pos[i])) {
                take(pos[i], normals ? &nrm[i] : nullptr);
                ++st.cellSamples;
            }
    }
    for (std::uint32_t i : cp.freeCells) {
        voxel::CellCoord c{};
        for (int a = 0; a < 3; ++a) c[a] = std::int32_t(std::floor((pos[i][a] - grid.origin[a]) / lambda));
        if (!crust.contains(c)) {
            ++st.droppedOutside;
            continue;
        }
        if (!accepted.free(pos[i])) continue;
        take(pos[i], normals ? &nrm[i] : nullptr);
        ++st.bridgeSamples;
    }
    return out;
}

} // namespace quadcrust::layout

namespace quadcrust::layout {

CrustHull crustHull(const io::RawGeometry& geom, const voxel::Crust& crust, const CrustSampleOptions& opts)
{
    using namespace geodesy;
    const std::string& file = geom.sourcePath;
    const voxel::GridSpec& grid = crust.grid();
    const double lambda = grid.voxelSize;
    const CellPoints cp = computeCellPoints(geom, crust, false, opts, "crust hull");
    CrustHull out;
    CrustHullStats& st = out.stats;

    // === Dense inside/outside labels over the crust's box grown by one cell.
    const voxel::CellBox b = crust.bounds();
    const voxel::CellCoord lo{b.lo[0] - 1, b.lo[1] - 1, b.lo[2] - 1};
    const std::int64_t dx = b.hi[0] - b.lo[0] + 3, dy = b.hi[1] - b.lo[1] + 3, dz = b.hi[2] - b.lo[2] + 3;
    if (dx * dy * dz > (std::int64_t(1) << 28))
        throw InputError(file, "crust hull: the crust's box of " + std::to_string(dx * dy * dz) +
                                   " cells is too large (at most 2^28); use a coarser voxel size");
    auto at = [&](std::int64_t x, std::int64_t y, std::int64_t z) { return std::size_t((z * dy + y) * dx + x); };
    std::vector<std::uint8_t> inside(std::size_t(dx * dy * dz), 0);
    for (const voxel::CellCoord& c : cp.cells) inside[at(c[0] - lo[0], c[1] - lo[1], c[2] - lo[2])] = 1;

    // Outside = empty cells 6-connected to the box's border (all of which are empty); every other
    // empty cell is a cavity and counts as inside. Then the two critical configurations of a
    // non-well-composed set are removed by making a cell inside, which may enclose new
    // cavities: repeated until nothing changes (inside only grows, so this ends).
    const std::int64_t step[3] = {1, dx, dx * dy};
    for (int round = 0; round < 1000; ++round) {
        std::vector<std::uint8_t> outside(inside.size(), 0);
        std::vector<std::size_t> queue;
        for (std::int64_t z = 0; z < dz; ++z)
            for (std::int64_t y = 0; y < dy; ++y)
                for (std::int64_t x = 0; x < dx; ++x)
                    if ((x == 0 || y == 0 || z == 0 || x == dx - 1 || y == dy - 1 || z == dz - 1) &&
                        !inside[at(x, y, z)]) {
                        outside[at(x, y, z)] = 1;
                        queue.push_back(at(x, y, z));
                    }
        for (std::size_t q = 0; q < queue.size(); ++q) {
            const std::size_t i = queue[q];
            const std::int64_t x = std::int64_t(i) % dx, y = std::int64_t(i) / dx % dy, z = std::int64_t(i) / (dx * dy);
            const std::int64_t c[3] = {x, y, z}, d[3] = {dx, dy, dz};
            for (int a = 0; a < 3; ++a)
                for (int s : {-1, 1}) {
                    if (c[a] + s < 0 || c[a] + s >= d[a]) continue;
                    const std::size_t j = std::size_t(std::int64_t(i) + s * step[a]);
                    if (!inside[j] && !outside[j]) {
                        outside[j] = 1;
                        queue.push_back(j);
                    }
                }
        }
        for (std::size_t i = 0; i < inside.size(); ++i)
            if (!inside[i] && !outside[i]) {
                inside[i] = 1;
                ++st.cavityCells;
            }
        bool changed = false;
        for (std::int64_t z = 0; z + 1 < dz; ++z)
            for (std::int64_t y = 0; y + 1 < dy; ++y)
                for (std::int64_t x = 0; x + 1 < dx; ++x) {
                    const std::size_t base = at(x, y, z);
                    // The 2×2×2 block, bit k = (kx, ky, kz).
                    std::size_t cell[8];
                    int count = 0;
                    for (int k = 0; k < 8; ++k) {
                        cell[k] = base + std::size_t((k & 1) * step[0] + (k >> 1 & 1) * step[1] + (k >> 2 & 1) * step[2]);
                        count += inside[cell[k]];
                    }
                    // C1: a 2×2 square (of the block's three through its corner 0) whose inside
                    // cells meet at an edge only.
                    for (int a = 0; a < 3; ++a) {
                        const int u = 1 << ((a + 1) % 3), v = 1 << ((a + 2) % 3);
                        const std::size_t p = cell[0], pu = cell[u], pv = cell[v], puv = cell[u | v];
                        if (inside[p] == inside[puv] && inside[pu] == inside[pv] && inside[p] != inside[pu]) {
                            inside[inside[p] ? pu : p] = 1;
                            ++st.addedCells;
                            changed = true;
                        }
                    }
                    // C2: two antipodal cells of one kind, the other six of the other.
                    if (count == 2 || count == 6) {
                        const std::uint8_t odd = count == 2 ? 1 : 0;
                        for (int k = 0; k < 4; ++k)
                            if (inside[cell[k]] == odd && inside[cell[7 - k]] == odd) {
                                // Join them: make inside a cell beside the first one (count 2), or
                                // one of the two outside cells (count 6).
                                inside[count == 2 ? cell[k ^ 1] : cell[k]] = 1;
                                ++st.addedCells;
                                changed = true;
                                break;
                            }
                    }
                }
        if (!changed) break;
    }

    // === Boundary faces (inside cell → outside neighbour), corners CCW seen from outside.
    std::unordered_map<std::uint64_t, std::uint32_t> vertexOf;
    std::vector<voxel::CellCoord> corners; // local lattice corner per vertex
    auto vertex = [&](const voxel::CellCoord& c) {
        const auto [it, fresh] = vertexOf.emplace(cellKey(c), std::uint32_t(corners.size()));
        if (fresh) corners.push_back(c);
        return it->second;
    };
    std::vector<std::array<std::uint32_t, 4>> quads;
    std::vector<Vec3> quadNormal;
    for (std::int64_t z = 0; z < dz; ++z)
        for (std::int64_t y = 0; y < dy; ++y)
            for (std::int64_t x = 0; x < dx; ++x) {
                if (!inside[at(x, y, z)]) continue;
                const std::int64_t c[3] = {x, y, z}, d[3] = {dx, dy, dz};
                for (int a = 0; a < 3; ++a)
                    for (int s : {-1, 1}) {
                        if (c[a] + s < 0 || c[a] + s >= d[a]) continue;
                        if (inside[std::size_t(std::int64_t(at(x, y, z)) + s * step[a])]) continue;
                        const int u = (a + 1) % 3, v = (a + 2) % 3;
                        voxel::CellCoord p{std::int32_t(x), std::int32_t(y), std::int32_t(z)};
                        if (s > 0) ++p[a];
                        voxel::CellCoord pu = p, puv = p, pv = p;
                        ++pu[u];
                        ++puv[u];
                        ++puv[v];
                        ++pv[v];
                        std::array<std::uint32_t, 4> q{vertex(p), vertex(pu), vertex(puv), vertex(pv)};
                        if (s < 0) std::swap(q[1], q[3]);
                        quads.push_back(q);
                        Vec3 n{0, 0, 0};
                        n[std::size_t(a)] = s;
                        quadNormal.push_back(n);
                    }
            }
    st.quads = quads.size();

    // === Vertex targets: the nearest point of the input elements of the solid cells around the
    // corner; with bridge cells only, the mean of their membrane points.
    const std::size_t nv = corners.size();
    std::vector<Vec3> lattice(nv), target(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        const voxel::CellCoord g{corners[i][0] + lo[0], corners[i][1] + lo[1], corners[i][2] + lo[2]};
        lattice[i] = grid.corner(g);
        target[i] = lattice[i];
        double best = std::numeric_limits<double>::infinity();
        Vec3 bridgeSum{0, 0, 0};
        int bridges = 0;
        for (int k = 0; k < 8; ++k) {
            const voxel::CellCoord c{g[0] - (k & 1), g[1] - (k >> 1 & 1), g[2] - (k >> 2 & 1)};
            const auto it = cp.index.find(cellKey(c));
            if (it == cp.index.end()) continue;
            const std::uint32_t ci = it->second;
            if (!cp.held[ci]) {
                bridgeSum = bridgeSum + cp.pos[ci];
                ++bridges;
                continue;
            }
            const std::int64_t s = crust.solidIndex(c);
            const auto faces = crust.facesInCell(std::size_t(s));
            if (!faces.empty()) {
                for (std::uint32_t f : faces) {
                    const Vec3 q = nearestOnFace(geom, f, lattice[i]);
                    const double dd = dot(q - lattice[i], q - lattice[i]);
                    if (dd < best) best = dd, target[i] = q;
                }
            } else if (cp.hasElement[ci]) {
                const double dd = dot(cp.pos[ci] - lattice[i], cp.pos[ci] - lattice[i]);
                if (dd < best) best = dd, target[i] = cp.pos[ci];
            }
        }
        if (!std::isfinite(best) && bridges > 0) target[i] = (1.0 / bridges) * bridgeSum;
        if (target[i] != lattice[i]) ++st.projected;
    }

    // === Triangles, with vertices held back part-way where a face would turn over: each round
    // halves the move of every vertex of a bad triangle (after five halvings it stays on the
    // lattice, where every face is fine). The split of each quad is the one whose worse
    // triangle faces the quad's outward normal best.
    std::vector<double> t(nv, 1.0);
    std::vector<std::array<std::uint32_t, 3>> tris;
    auto position = [&](std::uint32_t v) { return lattice[v] + t[v] * (target[v] - lattice[v]); };
    auto facing = [&](std::uint32_t a, std::uint32_t bb, std::uint32_t c, const Vec3& n) {
        const Vec3 pa = position(a);
        const Vec3 cr = cross(position(bb) - pa, position(c) - pa);
        const double len = norm(cr);
        return len > 1e-3 * lambda * lambda ? dot(cr, n) / len : -1.0;
    };
    constexpr double kMinFacing = 0.1;
    for (int round = 0; round < 32; ++round) {
        tris.clear();
        std::vector<char> bad(nv, 0);
        bool any = false;
        for (std::size_t k = 0; k < quads.size(); ++k) {
            const auto& q = quads[k];
            const Vec3& n = quadNormal[k];
            const double s1 = std::min(facing(q[0], q[1], q[2], n), facing(q[0], q[2], q[3], n));
            const double s2 = std::min(facing(q[0], q[1], q[3], n), facing(q[1], q[2], q[3], n));
            if (s1 >= s2) {
                tris.push_back({q[0], q[1], q[2]});
                tris.push_back({q[0], q[2], q[3]});
            } else {
                tris.push_back({q[0], q[1], q[3]});
                tris.push_back({q[1], q[2], q[3]});
            }
            if (std::max(s1, s2) < kMinFacing) {
                for (std::uint32_t v : q) bad[v] = 1;
                any = true;
            }
        }
        if (!any) break;
        for (std::size_t v = 0; v < nv; ++v)
            if (bad[v]) t[v] = round >= 5 ? 0.0 : 0.5 * t[v];
    }
    for (std::size_t v = 0; v < nv; ++v) st.heldBack += t[v] < 1 && target[v] != lattice[v] ? 1 : 0;

    // === Smoothing on the input: each vertex to its neighbours' mean, then back onto the nearest
    // input element around it (vertices that were held back stay off it), accepted only where no
    // incident triangle turns by more than 90° or degenerates. Removes the lattice's staircase,
    // whose curvature would otherwise seed singularities all over the cross field.
    std::vector<Vec3> P(nv);
    for (std::uint32_t v = 0; v < nv; ++v) P[v] = position(v);
    if (opts.hullSmoothingSteps > 0) {
        std::vector<std::vector<std::uint32_t>> ring(nv), incident(nv);
        for (std::uint32_t k = 0; k < tris.size(); ++k)
            for (int e = 0; e < 3; ++e) {
                ring[tris[k][e]].push_back(tris[k][(e + 1) % 3]);
                incident[tris[k][e]].push_back(k);
            }
        auto normalOf = [&](std::uint32_t k, const std::vector<Vec3>& X) {
            const auto& tr = tris[k];
            return cross(X[tr[1]] - X[tr[0]], X[tr[2]] - X[tr[0]]);
        };
        auto project = [&](const Vec3& p) {
            voxel::CellCoord c{};
            for (int a = 0; a < 3; ++a) c[a] = std::int32_t(std::floor((p[a] - grid.origin[a]) / lambda));
            Vec3 bestQ = p;
            double best = std::numeric_limits<double>::infinity();
            for (int k = 0; k < 27; ++k) {
                const voxel::CellCoord d{c[0] + k % 3 - 1, c[1] + k / 3 % 3 - 1, c[2] + k / 9 - 1};
                const std::int64_t si = crust.solidIndex(d);
                if (si < 0) continue;
                for (std::uint32_t f : crust.facesInCell(std::size_t(si))) {
                    const Vec3 q = nearestOnFace(geom, f, p);
                    const double dd = dot(q - p, q - p);
                    if (dd < best) best = dd, bestQ = q;
                }
            }
            return bestQ;
        };
        const double minArea = 1e-3 * lambda * lambda;
        for (int step = 0; step < opts.hullSmoothingSteps; ++step) {
            std::vector<Vec3> Q = P;
            for (std::uint32_t v = 0; v < nv; ++v) {
                Vec3 sum{0, 0, 0};
                for (std::uint32_t w : ring[v]) sum = sum + P[w];
                Q[v] = (1.0 / double(ring[v].size())) * sum;
                if (t[v] == 1 && target[v] != lattice[v]) Q[v] = project(Q[v]);
            }
            // Accept per vertex against the old positions of the others (Jacobi, deterministic).
            std::vector<Vec3> R = P;
            for (std::uint32_t v = 0; v < nv; ++v) {
                std::vector<Vec3>& X = R;
                const Vec3 keep = X[v];
                X[v] = Q[v];
                bool ok = true;
                for (std::uint32_t k : incident[v]) {
                    const Vec3 nNew = normalOf(k, X), nOld = normalOf(k, P);
                    if (norm(nNew) < minArea || dot(nNew, nOld) <= 0) ok = false;
                }
                if (!ok) X[v] = keep;
            }
            P = R;
        }
    }

    io::RawGeometry& m = out.mesh;
    m.sourcePath = geom.sourcePath;
    m.positions = P;
    for (const auto& tr : tris) m.addTriangle(tr[0], tr[1], tr[2]);
    m.fileFaces = m.faceCount();
    return out;
}

} // namespace quadcrust::layout
