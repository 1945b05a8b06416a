// SPDX-License-Identifier: MPL-2.0
/// @file mesh_stats.cpp
/// @brief Connectivity statistics of a polygon list with no manifold assumption.
///
/// Everything is derived from two flat tables instead of a half-edge structure, because the
/// inputs are exactly the files a half-edge structure cannot hold (soups, fins, bowties):
/// - an edge table: every corner-to-next-corner step with two distinct vertices, bucketed by its
///   smaller vertex with a counting sort (buckets are tiny, so sorting them is cheap and beats a
///   global sort or a hash map of edges by a wide margin on 10^7 corners);
/// - union-find forests over vertices (components, boundary loops) and over corners (the fans
///   around each vertex, which decide non-manifold vertices).
/// Duplicate faces and duplicate positions use open-addressing hash sets of indices.
#include "io/mesh_stats.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace quadcrust::io {

namespace detail {

/// @brief Union-find with path halving; roots are the smaller index of a merged pair, which
/// keeps the forest shallow enough in practice without a rank array.
class DisjointSets {
public:
    explicit DisjointSets(std::size_t n) : mParent(n) { reset(); }

    void reset()
    {
        for (std::size_t i = 0; i < mParent.size(); ++i) mParent[i] = static_cast<std::uint32_t>(i);
    }

    std::uint32_t find(std::uint32_t x)
    {
        while (mParent[x] != x) {
            mParent[x] = mParent[mParent[x]];
            x = mParent[x];
        }
        return x;
    }

    void unite(std::uint32_t a, std::uint32_t b)
    {
        a = find(a);
        b = find(b);
        if (a == b) return;
        if (a < b) std::swap(a, b);
        mParent[a] = b;
    }

    bool isRoot(std::uint32_t x) const { return mParent[x] == x; }

private:
    std::vector<std::uint32_t> mParent;
};

inline std::uint64_t mix64(std::uint64_t x)
{
    // splitmix64 finaliser: cheap and spreads consecutive indices over the whole table.
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    x ^= x >> 31;
    return x;
}

inline std::uint64_t hashDouble(double d)
{
    if (d == 0) d = 0; // -0.0 == 0.0, so both must hash alike
    std::uint64_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    return bits;
}

inline std::size_t tableSizeFor(std::size_t n)
{
    std::size_t size = 16;
    while (size < 2 * n) size *= 2;
    return size;
}

/// @brief One step corner -> next corner of a face with two distinct vertices, stored in the
/// bucket of its smaller vertex `lo`.
struct EdgeUse {
    std::uint32_t hiDir;    ///< larger vertex << 1 | (1 if the face walks hi -> lo)
    std::uint32_t loCorner; ///< corner (index into faceIndices) of the smaller vertex
    std::uint32_t hiCorner; ///< corner of the larger vertex
};

/// @brief A face's corners sorted by vertex, each with its corner index; small faces stay on
/// the stack so that the per-face pass never allocates.
class SortedCorners {
public:
    void assign(const std::uint32_t* idx, std::uint32_t n, std::uint32_t firstCorner)
    {
        mSize = n;
        if (n <= kInline) {
            mData = mInline;
        } else {
            mHeap.resize(n);
            mData = mHeap.data();
        }
        for (std::uint32_t i = 0; i < n; ++i) mData[i] = {idx[i], firstCorner + i};
        if (n <= kInline) {
            for (std::uint32_t i = 1; i < n; ++i) {
                const auto v = mData[i];
                std::uint32_t j = i;
                for (; j > 0 && mData[j - 1].first > v.first; --j) mData[j] = mData[j - 1];
                mData[j] = v;
            }
        } else {
            std::sort(mData, mData + n);
        }
    }

    std::uint32_t size() const { return mSize; }
    std::uint32_t vertex(std::uint32_t i) const { return mData[i].first; }
    std::uint32_t corner(std::uint32_t i) const { return mData[i].second; }

    bool sameVertices(const SortedCorners& other) const
    {
        if (mSize != other.mSize) return false;
        for (std::uint32_t i = 0; i < mSize; ++i)
            if (mData[i].first != other.mData[i].first) return false;
        return true;
    }

    std::uint64_t hash() const
    {
        std::uint64_t h = mix64(mSize);
        for (std::uint32_t i = 0; i < mSize; ++i) h = mix64(h ^ (mData[i].first + 0x9e3779b97f4a7c15ULL));
        return h;
    }

private:
    static constexpr std::uint32_t kInline = 16;
    std::pair<std::uint32_t, std::uint32_t> mInline[kInline];
    std::vector<std::pair<std::uint32_t, std::uint32_t>> mHeap;
    std::pair<std::uint32_t, std::uint32_t>* mData = mInline;
    std::uint32_t mSize = 0;
};

/// @brief Checks what RawGeometry's readers guarantee, so that a hand-built geometry with bad
/// offsets or indices fails with a message instead of reading out of bounds.
void validate(const RawGeometry& geom)
{
    const auto fail = [&](const std::string& what) {
        throw std::invalid_argument("computeStats: " + what);
    };
    if (geom.faceOffsets.empty() || geom.faceOffsets[0] != 0)
        fail("faceOffsets must start with 0");
    if (geom.fileFaces > geom.faceCount())
        fail("fileFaces " + std::to_string(geom.fileFaces) + " exceeds the face count " +
             std::to_string(geom.faceCount()));
    // Edge-table entries pack a vertex index and a direction bit into 32 bits.
    if (geom.vertexCount() > (std::size_t{1} << 31))
        fail("more than 2^31 vertices are not supported");
    const std::size_t nv = geom.vertexCount();
    for (std::size_t f = 0; f < geom.fileFaces; ++f) {
        if (geom.faceOffsets[f + 1] < geom.faceOffsets[f] ||
            geom.faceOffsets[f + 1] > geom.faceIndices.size())
            fail("faceOffsets of face " + std::to_string(f) + " are not increasing within faceIndices");
    }
    const std::uint32_t end = geom.faceOffsets[geom.fileFaces];
    for (std::uint32_t c = 0; c < end; ++c) {
        if (geom.faceIndices[c] >= nv)
            fail("corner " + std::to_string(c) + " references vertex " +
                 std::to_string(geom.faceIndices[c]) + " of " + std::to_string(nv));
    }
}

} // namespace detail

const char* kindName(GeometryKind kind)
{
    switch (kind) {
    case GeometryKind::Points: return "points";
    case GeometryKind::Mesh: return "mesh";
    case GeometryKind::Soup: return "soup";
    }
    return "unknown";
}

MeshStats computeStats(const RawGeometry& geom)
{
    using detail::EdgeUse;
    detail::validate(geom);

    MeshStats s;
    const std::size_t nv = geom.vertexCount();
    const std::size_t nf = geom.fileFaces;
    const std::uint32_t* const idx = geom.faceIndices.data();
    const std::uint32_t* const off = geom.faceOffsets.data();
    const std::uint32_t corners = off[nf];
    s.vertices = nv;
    s.faces = nf;

    // === Bounding box over every position, used or not (point sets have nothing else)
    if (nv > 0) {
        s.bboxMin = s.bboxMax = geom.positions[0];
        for (const auto& p : geom.positions) {
            for (int k = 0; k < 3; ++k) {
                s.bboxMin[k] = std::min(s.bboxMin[k], p[k]);
                s.bboxMax[k] = std::max(s.bboxMax[k], p[k]);
            }
        }
        const double dx = s.bboxMax[0] - s.bboxMin[0];
        const double dy = s.bboxMax[1] - s.bboxMin[1];
        const double dz = s.bboxMax[2] - s.bboxMin[2];
        s.diagonal = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    if (nf == 0) {
        // A point set: nothing is "referenced", but calling every point unreferenced would only
        // say that it is a point set, which `kind` already says.
        s.kind = GeometryKind::Points;
        return s;
    }

    // Per-vertex flags, one byte each: used, on a boundary edge, and a saturating fan count.
    enum : std::uint8_t { kUsed = 1, kBoundary = 2, kFanOne = 4, kFanMany = 8 };
    std::vector<std::uint8_t> flags(nv, 0);
    detail::DisjointSets vertexSets(nv);
    detail::DisjointSets cornerSets(corners);
    std::vector<std::uint32_t> bucketStart(nv + 1, 0);
    std::vector<std::uint64_t> smallDegrees(64, 0);

    // Duplicate faces: hash set of face ids keyed by the sorted vertex list (a multiset, so
    // [a,a,b] and [a,b,b] differ; that is what stats.jsonl's script does for degenerate faces).
    const std::size_t faceTableMask = detail::tableSizeFor(nf) - 1;
    constexpr std::uint32_t kEmpty = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> faceTable(faceTableMask + 1, kEmpty);
    std::vector<std::uint64_t> faceHash(nf);
    detail::SortedCorners sorted, candidate;

    // === Pass over faces: degrees, used vertices, components, degenerate/duplicate faces,
    // repeated corners, and the size of each edge bucket
    for (std::size_t f = 0; f < nf; ++f) {
        const std::uint32_t b = off[f], n = off[f + 1] - off[f];
        const std::uint32_t* fc = idx + b;
        if (n < smallDegrees.size()) ++smallDegrees[n];
        else ++s.facesByDegree[n];

        for (std::uint32_t i = 0; i < n; ++i) {
            flags[fc[i]] |= kUsed;
            if (i) vertexSets.unite(fc[0], fc[i]);
            const std::uint32_t a = fc[i], c = fc[i + 1 < n ? i + 1 : 0];
            if (a != c) ++bucketStart[std::min(a, c)];
        }

        sorted.assign(fc, n, b);
        std::uint32_t distinct = n ? 1 : 0;
        for (std::uint32_t i = 1; i < n; ++i) {
            if (sorted.vertex(i) != sorted.vertex(i - 1)) ++distinct;
            // A vertex met twice in one face is one wedge of that face around the vertex.
            else cornerSets.unite(sorted.corner(i - 1), sorted.corner(i));
        }
        if (distinct < 3) ++s.degenerateFaces;

        const std::uint64_t h = sorted.hash();
        faceHash[f] = h;
        for (std::size_t slot = h & faceTableMask;; slot = (slot + 1) & faceTableMask) {
            const std::uint32_t g = faceTable[slot];
            if (g == kEmpty) {
                faceTable[slot] = static_cast<std::uint32_t>(f);
                break;
            }
            if (faceHash[g] != h) continue;
            candidate.assign(idx + off[g], off[g + 1] - off[g], off[g]);
            if (candidate.sameVertices(sorted)) {
                ++s.duplicateFaces;
                break;
            }
        }
    }
    for (std::size_t d = 0; d < smallDegrees.size(); ++d)
        if (smallDegrees[d]) s.facesByDegree[static_cast<std::uint32_t>(d)] = smallDegrees[d];
    // Freed early: the edge table below is the peak of memory use.
    std::vector<std::uint32_t>().swap(faceTable);
    std::vector<std::uint64_t>().swap(faceHash);

    std::uint64_t used = 0;
    for (std::size_t v = 0; v < nv; ++v) {
        if (!(flags[v] & kUsed)) continue;
        ++used;
        if (vertexSets.isRoot(static_cast<std::uint32_t>(v))) ++s.components;
    }
    s.unreferencedVertices = nv - used;

    // === Duplicate positions among used vertices (exact equality, so +0 == -0)
    {
        const std::size_t mask = detail::tableSizeFor(used) - 1;
        std::vector<std::uint32_t> table(mask + 1, kEmpty);
        for (std::size_t v = 0; v < nv; ++v) {
            if (!(flags[v] & kUsed)) continue;
            const auto& p = geom.positions[v];
            const std::uint64_t h = detail::mix64(
                detail::hashDouble(p[0]) ^
                detail::mix64(detail::hashDouble(p[1]) ^ detail::mix64(detail::hashDouble(p[2]))));
            for (std::size_t slot = h & mask;; slot = (slot + 1) & mask) {
                const std::uint32_t w = table[slot];
                if (w == kEmpty) {
                    table[slot] = static_cast<std::uint32_t>(v);
                    break;
                }
                if (geom.positions[w] == p) {
                    ++s.duplicatePositionVertices;
                    break;
                }
            }
        }
    }

    // === Edge table: counting sort of edge uses by their smaller vertex
    std::uint32_t total = 0;
    for (std::size_t v = 0; v <= nv; ++v) {
        const std::uint32_t count = bucketStart[v];
        bucketStart[v] = total;
        total += count;
    }
    std::vector<EdgeUse> uses(total);
    {
        std::vector<std::uint32_t> fill(bucketStart.begin(), bucketStart.end() - 1);
        for (std::size_t f = 0; f < nf; ++f) {
            const std::uint32_t b = off[f], e = off[f + 1];
            for (std::uint32_t c = b; c < e; ++c) {
                const std::uint32_t cn = c + 1 < e ? c + 1 : b;
                const std::uint32_t a = idx[c], z = idx[cn];
                if (a == z) continue; // a self-pair is no edge (stats.jsonl agrees)
                if (a < z) uses[fill[a]++] = {z << 1, c, cn};
                else uses[fill[z]++] = {(a << 1) | 1u, cn, c};
            }
        }
    }

    // === Per bucket: group the uses of one edge, classify it, join the fans it bridges
    vertexSets.reset(); // from here on it holds the boundary-edge graph
    for (std::size_t lo = 0; lo < nv; ++lo) {
        EdgeUse* const first = uses.data() + bucketStart[lo];
        EdgeUse* const last = uses.data() + bucketStart[lo + 1];
        if (first == last) continue;
        const auto byHi = [](const EdgeUse& x, const EdgeUse& y) { return x.hiDir < y.hiDir; };
        if (last - first <= 16) {
            for (EdgeUse* p = first + 1; p < last; ++p) {
                const EdgeUse u = *p;
                EdgeUse* q = p;
                for (; q > first && q[-1].hiDir > u.hiDir; --q) *q = q[-1];
                *q = u;
            }
        } else {
            std::sort(first, last, byHi);
        }
        for (EdgeUse* run = first; run < last;) {
            const std::uint32_t hi = run->hiDir >> 1;
            EdgeUse* runEnd = run;
            std::uint64_t forward = 0, backward = 0;
            for (; runEnd < last && (runEnd->hiDir >> 1) == hi; ++runEnd) {
                (runEnd->hiDir & 1u) ? ++backward : ++forward;
                // Faces on one edge are one fan around each of its two vertices.
                cornerSets.unite(run->loCorner, runEnd->loCorner);
                cornerSets.unite(run->hiCorner, runEnd->hiCorner);
            }
            const std::uint64_t count = forward + backward;
            ++s.edges;
            if (count == 1) {
                ++s.boundaryEdges;
                vertexSets.unite(static_cast<std::uint32_t>(lo), hi);
                flags[lo] |= kBoundary;
                flags[hi] |= kBoundary;
            } else if (count > 2) {
                ++s.nonmanifoldEdges;
            }
            // stats.jsonl counts each directed edge that repeats once, however often it repeats.
            s.inconsistentEdges += (forward > 1) + (backward > 1);
            run = runEnd;
        }
    }
    std::vector<EdgeUse>().swap(uses);

    for (std::size_t v = 0; v < nv; ++v)
        if ((flags[v] & kBoundary) && vertexSets.isRoot(static_cast<std::uint32_t>(v))) ++s.boundaryLoops;

    // === Fans: every corner-set root is one fan of its vertex
    for (std::uint32_t c = 0; c < corners; ++c) {
        if (!cornerSets.isRoot(c)) continue;
        std::uint8_t& fl = flags[idx[c]];
        fl |= (fl & kFanOne) ? kFanMany : kFanOne;
    }
    for (std::size_t v = 0; v < nv; ++v)
        if (flags[v] & kFanMany) ++s.nonmanifoldVertices;

    s.eulerCharacteristic = static_cast<std::int64_t>(used) - static_cast<std::int64_t>(s.edges) +
                            static_cast<std::int64_t>(nf);
    const bool soup = s.duplicatePositionVertices > 0 || s.nonmanifoldEdges > 0 ||
                      (s.components > 1 && s.boundaryEdges > 0);
    s.kind = soup ? GeometryKind::Soup : GeometryKind::Mesh;
    return s;
}

} // namespace quadcrust::io
