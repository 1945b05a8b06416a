// SPDX-License-Identifier: MPL-2.0
/// @file surface_mesh.cpp
/// @brief Builds SurfaceMesh adjacency and 1-ring polar angles from RawGeometry polygons.
#include "geodesy/surface_mesh.h"

#include "io/errors.h"
#include "io/raw_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace quadcrust::geodesy {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

/// @brief Any unit vector perpendicular to unit @p n.
Vec3 perpendicular(const Vec3& n)
{
    const Vec3 a = std::abs(n[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    return normalized(cross(n, a));
}

/// @brief One face corner at a vertex v: the sector from the half-edge v → a counter-clockwise
/// (face orientation) to v → b, where a follows v in the face and b precedes it.
struct RingCorner {
    std::uint32_t a, b;
    double angle;
};

/// @brief Scratch space of walkFan(), reused across vertices.
struct FanScratch {
    std::vector<std::uint32_t> next, prevCount;
    std::vector<double> corner;
};

/// @brief The polar angles of the SurfaceMesh class doc for the half-edges from one vertex to
/// @p targets (ascending), from the @p corners of its incident faces: if the corners form one
/// consistently oriented fan that visits every target once, writes angle[i] for targets[i] and
/// the total @p ring (2π for a closed fan) and returns true; otherwise returns false.
bool walkFan(const std::vector<std::uint32_t>& targets, const std::vector<RingCorner>& corners,
             std::vector<double>& angle, double& ring, FanScratch& w)
{
    const auto deg = static_cast<std::uint32_t>(targets.size());
    auto local = [&](std::uint32_t t) {
        return static_cast<std::uint32_t>(std::lower_bound(targets.begin(), targets.end(), t) - targets.begin());
    };
    w.next.assign(deg, kNone);
    w.prevCount.assign(deg, 0);
    w.corner.assign(deg, 0.0);
    angle.assign(deg, 0.0);
    for (const RingCorner& c : corners) {
        const std::uint32_t la = local(c.a), lb = local(c.b);
        if (w.next[la] != kNone) return false; // two faces leave a on the same side
        w.next[la] = lb;
        ++w.prevCount[lb];
        w.corner[la] = c.angle;
    }
    std::uint32_t start = 0, starts = 0;
    for (std::uint32_t l = 0; l < deg; ++l) {
        if (w.prevCount[l] > 1) return false;
        if (w.prevCount[l] == 0) {
            start = l;
            ++starts;
        }
    }
    const auto faces = static_cast<std::uint32_t>(corners.size());
    const bool cycle = starts == 0 && faces == deg;
    const bool chain = starts == 1 && faces + 1 == deg;
    if (!cycle && !chain) return false;
    // Walk the fan; it must visit every neighbour exactly once.
    double sum = 0;
    std::uint32_t l = start, visited = 0;
    while (visited <= deg) {
        angle[l] = sum;
        ++visited;
        if (w.next[l] == kNone) break; // end of a boundary fan
        sum += w.corner[l];
        l = w.next[l];
        if (l == start) break; // closed fan: sum is the full ring angle
    }
    if (visited != deg) return false;
    ring = kTwoPi;
    if (cycle && sum > 0) {
        const double scale = kTwoPi / sum;
        for (double& a : angle) a *= scale;
    } else if (chain) {
        ring = sum;
    }
    return true;
}

/// @brief Unsigned angle at the origin between @p da and @p db, in [0, π].
double cornerAngle(const Vec3& da, const Vec3& db) { return std::atan2(norm(cross(da, db)), dot(da, db)); }

} // namespace

SurfaceMesh::SurfaceMesh(const io::RawGeometry& geom)
{
    const std::size_t nv = geom.vertexCount();
    if (nv >= kNone || geom.faceIndices.size() >= kNone)
        throw InputError(geom.sourcePath, "too many elements for 32-bit geodesy mesh indices");
    mPositions.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        const auto& p = geom.positions[i];
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            throw InputError(geom.sourcePath,
                             "vertex " + std::to_string(i) + " has a non-finite coordinate");
        mPositions[i] = {p[0], p[1], p[2]};
    }
    {
        // Squared lengths must neither overflow nor underflow (both give silently wrong
        // distances: inf or 0), so the model's size must stay well inside double's range.
        double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, longest = 0, largest = 0;
        for (std::size_t i = 0; i < nv; ++i)
            for (int a = 0; a < 3; ++a) {
                const double c = mPositions[i][a];
                lo[a] = i ? std::min(lo[a], c) : c;
                hi[a] = i ? std::max(hi[a], c) : c;
                largest = std::max(largest, std::abs(c));
            }
        for (int a = 0; a < 3; ++a) longest = std::max(longest, hi[a] - lo[a]);
        if (largest > 1e30 || (longest > 0 && longest < 1e-30)) {
            char msg[160];
            std::snprintf(msg, sizeof msg, "model size %.3g, largest coordinate %.3g: outside [1e-30, 1e30] "
                          "model units; rescale the model", longest, largest);
            throw InputError(geom.sourcePath, msg);
        }
    }

    // === Fan-triangulate the polygons
    for (std::size_t f = 0; f < geom.faceCount(); ++f) {
        const std::uint32_t deg = geom.faceDegree(f);
        const std::uint32_t* idx = geom.faceBegin(f);
        for (std::uint32_t c = 0; c < deg; ++c)
            if (idx[c] >= nv)
                throw InputError(geom.sourcePath, "face " + std::to_string(f) + ": index " +
                                                      std::to_string(idx[c]) + " out of range [0, " +
                                                      std::to_string(nv) + ")");
        for (std::uint32_t c = 1; c + 1 < deg; ++c) {
            const std::uint32_t a = idx[0], b = idx[c], d = idx[c + 1];
            if (a == b || b == d || a == d) continue; // spans no area and adds no edge
            mTriangles.push_back({a, b, d});
            mSourceFace.push_back(static_cast<std::uint32_t>(f));
        }
    }
    const std::size_t nf = mTriangles.size();

    // === Unique edges and edge-face incidence
    struct Corner {
        std::uint64_t key;
        std::uint32_t face;
        std::uint32_t local;
    };
    std::vector<Corner> corners;
    corners.reserve(3 * nf);
    for (std::uint32_t f = 0; f < nf; ++f)
        for (std::uint32_t i = 0; i < 3; ++i) {
            std::uint64_t a = mTriangles[f][i], b = mTriangles[f][(i + 1) % 3];
            if (a > b) std::swap(a, b);
            corners.push_back({(a << 32) | b, f, i});
        }
    std::sort(corners.begin(), corners.end(), [](const Corner& x, const Corner& y) {
        return x.key != y.key ? x.key < y.key : x.face != y.face ? x.face < y.face : x.local < y.local;
    });
    mFaceEdges.resize(nf);
    mEdgeFaceOffsets.push_back(0);
    for (std::size_t i = 0; i < corners.size();) {
        const std::uint64_t key = corners[i].key;
        const auto e = static_cast<std::uint32_t>(mEdges.size());
        mEdges.push_back({static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key)});
        for (; i < corners.size() && corners[i].key == key; ++i) {
            mFaceEdges[corners[i].face][corners[i].local] = e;
            mEdgeFaces.push_back(corners[i].face);
        }
        mEdgeFaceOffsets.push_back(static_cast<std::uint32_t>(mEdgeFaces.size()));
    }
    const std::size_t ne = mEdges.size();

    // === Slots (outgoing half-edges), sorted by target for findSlot and determinism
    mSlotOffsets.assign(nv + 1, 0);
    for (const auto& e : mEdges) {
        ++mSlotOffsets[e[0] + 1];
        ++mSlotOffsets[e[1] + 1];
    }
    for (std::size_t v = 0; v < nv; ++v) mSlotOffsets[v + 1] += mSlotOffsets[v];
    mSlotTarget.resize(2 * ne);
    mSlotEdge.resize(2 * ne);
    {
        std::vector<std::uint32_t> fill(mSlotOffsets.begin(), mSlotOffsets.end() - 1);
        // Edges are sorted by (first, second); inserting in that order leaves each vertex's
        // slots sorted by target for the "first" side, so sort afterwards for both sides.
        for (std::uint32_t e = 0; e < ne; ++e) {
            const auto [a, b] = mEdges[e];
            mSlotTarget[fill[a]] = b;
            mSlotEdge[fill[a]++] = e;
            mSlotTarget[fill[b]] = a;
            mSlotEdge[fill[b]++] = e;
        }
        std::vector<std::pair<std::uint32_t, std::uint32_t>> tmp;
        for (std::size_t v = 0; v < nv; ++v) {
            tmp.clear();
            for (std::uint32_t s = mSlotOffsets[v]; s < mSlotOffsets[v + 1]; ++s)
                tmp.emplace_back(mSlotTarget[s], mSlotEdge[s]);
            std::sort(tmp.begin(), tmp.end());
            for (std::uint32_t s = mSlotOffsets[v], i = 0; s < mSlotOffsets[v + 1]; ++s, ++i) {
                mSlotTarget[s] = tmp[i].first;
                mSlotEdge[s] = tmp[i].second;
            }
        }
    }
    mSlotTwin.resize(2 * ne);
    for (std::uint32_t v = 0; v < nv; ++v)
        for (std::uint32_t s = mSlotOffsets[v]; s < mSlotOffsets[v + 1]; ++s)
            mSlotTwin[s] = findSlot(mSlotTarget[s], v);

    // === Vertex-face incidence
    mVertexFaceOffsets.assign(nv + 1, 0);
    for (const auto& t : mTriangles)
        for (std::uint32_t c : t) ++mVertexFaceOffsets[c + 1];
    for (std::size_t v = 0; v < nv; ++v) mVertexFaceOffsets[v + 1] += mVertexFaceOffsets[v];
    mVertexFaces.resize(3 * nf);
    {
        std::vector<std::uint32_t> fill(mVertexFaceOffsets.begin(), mVertexFaceOffsets.end() - 1);
        for (std::uint32_t f = 0; f < nf; ++f)
            for (std::uint32_t c : mTriangles[f]) mVertexFaces[fill[c]++] = f;
    }

    // === Normals
    mFaceNormals.resize(nf);
    mVertexNormals.assign(nv, Vec3{0, 0, 0});
    for (std::uint32_t f = 0; f < nf; ++f) {
        const auto& t = mTriangles[f];
        const Vec3 n = cross(mPositions[t[1]] - mPositions[t[0]], mPositions[t[2]] - mPositions[t[0]]);
        mFaceNormals[f] = normalized(n);
        for (std::uint32_t c : t) mVertexNormals[c] = mVertexNormals[c] + n; // area weighted
    }
    for (auto& n : mVertexNormals) n = normalized(n);
    mEdgeNormals.resize(ne);
    for (std::uint32_t e = 0; e < ne; ++e) {
        Vec3 n{0, 0, 0};
        for (std::uint32_t i = mEdgeFaceOffsets[e]; i < mEdgeFaceOffsets[e + 1]; ++i)
            n = n + mFaceNormals[mEdgeFaces[i]];
        if (norm(n) < 1e-12) n = mVertexNormals[mEdges[e][0]] + mVertexNormals[mEdges[e][1]];
        const Vec3 d = normalized(mPositions[mEdges[e][1]] - mPositions[mEdges[e][0]]);
        n = n - dot(n, d) * d; // exactly perpendicular to the edge
        if (norm(n) < 1e-12) n = perpendicular(d);
        mEdgeNormals[e] = normalized(n);
    }

    // === 1-ring polar angles
    mSlotAngle.assign(2 * ne, 0.0);
    mRingAngle.assign(nv, kTwoPi);
    FanScratch scratch;
    std::vector<std::uint32_t> targets;
    std::vector<RingCorner> ringCorners;
    std::vector<double> angle;
    // Fallback for vertices that are no single fan: project onto the vertex normal's tangent plane.
    auto projectedAngle = [&](std::uint32_t v, std::uint32_t s) {
        Vec3 n = mVertexNormals[v];
        if (norm(n) == 0) n = {0, 0, 1};
        const Vec3 t1 = perpendicular(n), t2 = cross(n, t1);
        const Vec3 d = mPositions[mSlotTarget[s]] - mPositions[v];
        const double a = std::atan2(dot(d, t2), dot(d, t1));
        return a < 0 ? a + kTwoPi : a;
    };
    for (std::uint32_t v = 0; v < nv; ++v) {
        const std::uint32_t s0 = mSlotOffsets[v], deg = mSlotOffsets[v + 1] - s0;
        if (deg == 0) continue;
        targets.assign(mSlotTarget.begin() + s0, mSlotTarget.begin() + s0 + deg);
        ringCorners.clear();
        for (std::uint32_t i = mVertexFaceOffsets[v]; i < mVertexFaceOffsets[v + 1]; ++i) {
            const auto& t = mTriangles[mVertexFaces[i]];
            const int p = t[0] == v ? 0 : t[1] == v ? 1 : 2;
            const std::uint32_t a = t[(p + 1) % 3], b = t[(p + 2) % 3];
            ringCorners.push_back({a, b, cornerAngle(mPositions[a] - mPositions[v], mPositions[b] - mPositions[v])});
        }
        if (walkFan(targets, ringCorners, angle, mRingAngle[v], scratch)) {
            std::copy(angle.begin(), angle.end(), mSlotAngle.begin() + s0);
            continue;
        }
        mRingAngle[v] = kTwoPi;
        for (std::uint32_t s = s0; s < s0 + deg; ++s) mSlotAngle[s] = projectedAngle(v, s);
    }

    // === Polygon edge graph: sides and corners of the input polygons (9.6.2)
    // Ring faces: polygons of degree > 3 with distinct corners as they are, all other faces as
    // their fan triangles. Without such a polygon the two graphs coincide and nothing is stored.
    std::vector<std::uint32_t> ringOffsets{0}, ring;
    bool anyPolygon = false;
    std::vector<std::uint32_t> sorted;
    for (std::size_t f = 0, t = 0; f < geom.faceCount(); ++f) {
        const std::uint32_t deg = geom.faceDegree(f);
        const std::uint32_t* idx = geom.faceBegin(f);
        sorted.assign(idx, idx + deg);
        std::sort(sorted.begin(), sorted.end());
        const bool polygon = deg > 3 && std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
        for (; t < nf && mSourceFace[t] == f; ++t)
            if (!polygon) {
                ring.insert(ring.end(), mTriangles[t].begin(), mTriangles[t].end());
                ringOffsets.push_back(static_cast<std::uint32_t>(ring.size()));
            }
        if (polygon) {
            anyPolygon = true;
            ring.insert(ring.end(), idx, idx + deg);
            ringOffsets.push_back(static_cast<std::uint32_t>(ring.size()));
        }
    }
    if (!anyPolygon) return;
    const std::size_t nr = ringOffsets.size() - 1;
    mEdgeIsSide.assign(ne, 0);
    std::vector<std::uint32_t> vertexRingOffsets(nv + 1, 0), vertexRing; // (ring face, corner)
    for (std::size_t r = 0; r < nr; ++r) {
        const std::uint32_t b = ringOffsets[r], n = ringOffsets[r + 1] - b;
        for (std::uint32_t c = 0; c < n; ++c) {
            // Each polygon side is also a side of one of its fan triangles, so it has a slot.
            mEdgeIsSide[mSlotEdge[findSlot(ring[b + c], ring[b + (c + 1) % n])]] = 1;
            ++vertexRingOffsets[ring[b + c] + 1];
        }
    }
    for (std::uint8_t side : mEdgeIsSide) mDiagonals += side ? 0 : 1;
    for (std::size_t v = 0; v < nv; ++v) vertexRingOffsets[v + 1] += vertexRingOffsets[v];
    vertexRing.resize(vertexRingOffsets[nv]);
    {
        std::vector<std::uint32_t> fill(vertexRingOffsets.begin(), vertexRingOffsets.end() - 1);
        for (std::uint32_t r = 0; r < nr; ++r)
            for (std::uint32_t i = ringOffsets[r]; i < ringOffsets[r + 1]; ++i) vertexRing[fill[ring[i]]++] = i;
    }
    mPolySlotAngle.assign(2 * ne, std::numeric_limits<double>::quiet_NaN());
    mPolyRingAngle.assign(nv, kTwoPi);
    std::vector<std::uint32_t> sideSlots;
    for (std::uint32_t v = 0; v < nv; ++v) {
        targets.clear();
        sideSlots.clear();
        for (std::uint32_t s = mSlotOffsets[v]; s < mSlotOffsets[v + 1]; ++s)
            if (mEdgeIsSide[mSlotEdge[s]]) {
                targets.push_back(mSlotTarget[s]);
                sideSlots.push_back(s);
            }
        if (targets.empty()) continue;
        ringCorners.clear();
        for (std::uint32_t i = vertexRingOffsets[v]; i < vertexRingOffsets[v + 1]; ++i) {
            const std::uint32_t at = vertexRing[i];
            const std::uint32_t r = static_cast<std::uint32_t>(
                std::upper_bound(ringOffsets.begin(), ringOffsets.end(), at) - ringOffsets.begin() - 1);
            const std::uint32_t b0 = ringOffsets[r], n = ringOffsets[r + 1] - b0, c = at - b0;
            const std::uint32_t a = ring[b0 + (c + 1) % n], b = ring[b0 + (c + n - 1) % n];
            const Vec3 da = mPositions[a] - mPositions[v], db = mPositions[b] - mPositions[v];
            double angleAt = cornerAngle(da, db);
            if (n > 3) {
                // A reflex corner of a non-convex polygon: its sector is the larger one, on the
                // far side of the polygon's (Newell) normal.
                Vec3 newell{0, 0, 0};
                for (std::uint32_t k = 0; k < n; ++k)
                    newell = newell + cross(mPositions[ring[b0 + k]], mPositions[ring[b0 + (k + 1) % n]]);
                if (dot(cross(da, db), newell) < 0) angleAt = kTwoPi - angleAt;
            }
            ringCorners.push_back({a, b, angleAt});
        }
        if (walkFan(targets, ringCorners, angle, mPolyRingAngle[v], scratch)) {
            for (std::size_t i = 0; i < sideSlots.size(); ++i) mPolySlotAngle[sideSlots[i]] = angle[i];
            continue;
        }
        mPolyRingAngle[v] = kTwoPi;
        for (std::uint32_t s : sideSlots) mPolySlotAngle[s] = projectedAngle(v, s);
    }
}

std::uint32_t SurfaceMesh::findSlot(std::uint32_t a, std::uint32_t b) const
{
    const auto first = mSlotTarget.begin() + mSlotOffsets[a];
    const auto last = mSlotTarget.begin() + mSlotOffsets[a + 1];
    const auto it = std::lower_bound(first, last, b);
    return it != last && *it == b ? static_cast<std::uint32_t>(it - mSlotTarget.begin()) : kNone;
}

double SurfaceMesh::meanEdgeLength() const
{
    if (mEdges.empty()) return 0;
    double sum = 0;
    for (const auto& e : mEdges) sum += norm(mPositions[e[1]] - mPositions[e[0]]);
    return sum / static_cast<double>(mEdges.size());
}

} // namespace quadcrust::geodesy
