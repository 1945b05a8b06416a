// SPDX-License-Identifier: MPL-2.0
/// @file mesh_stats.cpp
/// @brief Connectivity statistics of a polygon list with no manifold assumption.
///
/// Written by hand on flat tables rather than on OpenMesh's half-edge structure, because the
/// inputs that matter here (soups, fins, bowties, duplicate faces) are exactly the ones a
/// half-edge structure refuses or silently repairs. Two counting sorts by vertex carry it all:
/// - the wedges of each vertex (its corners, as the face's previous and next vertex): sorting a
///   vertex's few neighbours groups the uses of each edge (v, w) at its smaller end, and a tiny
///   union-find over the wedges gives the fans around v;
/// - the faces whose smallest vertex is v: duplicate faces can only meet in the same bucket.
/// Buckets are small, so this beats a global sort or a hash map of edges by a wide margin on
/// 10^7 corners, and both passes stream through the faces in file order. Union-find over
/// vertices gives components and boundary loops; a hash set gives duplicate positions.
#include "io/mesh_stats.h"

#include "io/detail/large_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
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
    LargeArray<std::uint32_t> mParent;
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

/// @brief One corner seen from its vertex: the vertices before and after it in its face.
/// Corners of one face at one vertex (a face that passes a vertex twice) are stored next to
/// each other; all but the first carry kSameFace in `prev`.
struct Wedge {
    std::uint32_t prev;
    std::uint32_t next;
};
constexpr std::uint32_t kSameFace = 1u << 31;

/// @brief Marks a face key that is a hash of the sorted corners (faces that are not triangles)
/// rather than the exact pair of a triangle's two larger vertices.
constexpr std::uint64_t kHashedKey = 1ull << 63;

/// @brief Sorts the short per-vertex lists: insertion sort for the usual handful of items,
/// std::sort for the rare high-valence vertex.
template <typename T>
void sortShort(T* first, T* last)
{
    if (last - first < 2) return; // also keeps `first + 1` off an empty (possibly null) range
    if (last - first > 16) {
        std::sort(first, last);
        return;
    }
    for (T* p = first + 1; p < last; ++p) {
        const T x = *p;
        T* q = p;
        for (; q > first && x < q[-1]; --q) *q = q[-1];
        *q = x;
    }
}

/// @brief A face's corners sorted by vertex, each with its position in the face; faces of up
/// to 16 corners stay on the stack, so the per-face passes do not allocate.
class SortedCorners {
public:
    void assign(const std::uint32_t* idx, std::uint32_t n)
    {
        mSize = n;
        if (n <= kInline) {
            mData = mInline;
        } else {
            mHeap.resize(n);
            mData = mHeap.data();
        }
        for (std::uint32_t i = 0; i < n; ++i) mData[i] = {idx[i], i};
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
    /// @brief Where the i-th smallest corner sits in the face (0-based).
    std::uint32_t position(std::uint32_t i) const { return mData[i].second; }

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
    // Wedges keep a flag in the top bit of a vertex index.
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
    using detail::Wedge;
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
        // A point set: calling every point "unreferenced" would only repeat what `kind` says.
        s.kind = GeometryKind::Points;
        return s;
    }

    // Per-vertex flags, one byte each.
    enum : std::uint8_t { kUsed = 1, kBoundary = 2 };
    detail::LargeArray<std::uint8_t> flags(nv, 0);
    detail::DisjointSets vertexSets(nv);
    // Counting-sort buckets per vertex: its corners (wedges), and the faces whose smallest
    // vertex it is (duplicate faces can only meet there).
    detail::LargeArray<std::uint32_t> wedgeStart(nv + 1, 0);
    detail::LargeArray<std::uint32_t> faceStart(nv + 1, 0);
    std::vector<std::uint64_t> smallDegrees(64, 0);
    std::uint64_t emptyFaces = 0, polygons = 0;
    detail::SortedCorners sorted, candidate;

    // === Pass 1 over faces: degrees, used vertices, components, degenerate faces, bucket sizes
    for (std::size_t f = 0; f < nf; ++f) {
        const std::uint32_t n = off[f + 1] - off[f];
        const std::uint32_t* fc = idx + off[f];
        if (n < smallDegrees.size()) ++smallDegrees[n];
        else ++s.facesByDegree[n];
        if (n == 0) {
            ++emptyFaces;
            continue;
        }
        for (std::uint32_t i = 0; i < n; ++i) {
            flags[fc[i]] |= kUsed;
            ++wedgeStart[fc[i]];
            if (i) vertexSets.unite(fc[0], fc[i]);
        }
        sorted.assign(fc, n);
        std::uint32_t distinct = 1;
        for (std::uint32_t i = 1; i < n; ++i) distinct += sorted.vertex(i) != sorted.vertex(i - 1);
        if (distinct < 3) ++s.degenerateFaces;
        ++faceStart[sorted.vertex(0)];
        if (n != 3) ++polygons;
    }
    for (std::size_t d = 0; d < smallDegrees.size(); ++d)
        if (smallDegrees[d]) s.facesByDegree[static_cast<std::uint32_t>(d)] = smallDegrees[d];
    s.degenerateFaces += emptyFaces;
    if (emptyFaces > 1) s.duplicateFaces += emptyFaces - 1;

    std::uint64_t used = 0;
    for (std::size_t v = 0; v < nv; ++v) {
        if (!(flags[v] & kUsed)) continue;
        ++used;
        if (vertexSets.isRoot(static_cast<std::uint32_t>(v))) ++s.components;
    }
    s.unreferencedVertices = nv - used;

    // === Duplicate positions among used vertices (exact equality, so +0 == -0)
    constexpr std::uint32_t kEmpty = std::numeric_limits<std::uint32_t>::max();
    {
        const std::size_t mask = detail::tableSizeFor(used) - 1;
        detail::LargeArray<std::uint32_t> table(mask + 1, kEmpty);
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

    // === Pass 2 over faces: fill the buckets
    // Bucket counts become end positions and the fill counts down, so that afterwards
    // bucket v is [start[v], start[v + 1]) without a second offsets array.
    const auto countsToEnds = [nv](detail::LargeArray<std::uint32_t>& start) {
        std::uint32_t sum = 0;
        for (std::size_t v = 0; v < nv; ++v) start[v] = sum += start[v];
        start[nv] = sum;
        return sum;
    };
    countsToEnds(wedgeStart);
    const std::uint32_t keyedFaces = countsToEnds(faceStart);
    detail::LargeArray<Wedge> wedges(corners);
    detail::LargeArray<std::uint64_t> faceKeys(keyedFaces);
    detail::LargeArray<std::uint32_t> faceIds(polygons ? keyedFaces : 0); // only hashed keys need them
    for (std::size_t f = 0; f < nf; ++f) {
        const std::uint32_t n = off[f + 1] - off[f];
        if (n == 0) continue;
        const std::uint32_t* fc = idx + off[f];
        sorted.assign(fc, n);
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t v = sorted.vertex(i), p = sorted.position(i);
            const std::uint32_t prev = fc[p ? p - 1 : n - 1], next = fc[p + 1 < n ? p + 1 : 0];
            const bool sameFace = i && sorted.vertex(i - 1) == v;
            wedges[--wedgeStart[v]] = {prev | (sameFace ? detail::kSameFace : 0u), next};
        }
        const std::uint32_t slot = --faceStart[sorted.vertex(0)];
        faceKeys[slot] = n == 3 ? (std::uint64_t{sorted.vertex(1)} << 32 | sorted.vertex(2))
                                : (sorted.hash() | detail::kHashedKey);
        if (polygons) faceIds[slot] = static_cast<std::uint32_t>(f);
    }

    // === Per vertex: its edges to larger vertices, its fans, the faces it is smallest in
    vertexSets.reset(); // from here on it holds the boundary-edge graph
    std::vector<std::uint64_t> nbr;        // (w << 33 | dir << 32 | wedge) per neighbour w
    std::vector<std::uint32_t> fanParent;  // union-find over the vertex's wedges
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed; // (face key, slot)
    std::vector<std::uint32_t> distinctFaces;
    const auto fanFind = [&fanParent](std::uint32_t x) {
        while (fanParent[x] != x) x = fanParent[x] = fanParent[fanParent[x]];
        return x;
    };
    const auto fanUnite = [&](std::uint32_t a, std::uint32_t b) {
        a = fanFind(a);
        b = fanFind(b);
        if (a != b) fanParent[std::max(a, b)] = std::min(a, b);
    };
    for (std::uint32_t v = 0; v < nv; ++v) {
        const Wedge* const w0 = wedges.data() + wedgeStart[v];
        const std::uint32_t k = wedgeStart[v + 1] - wedgeStart[v];
        if (k == 0) continue;

        fanParent.resize(k);
        nbr.clear();
        for (std::uint32_t j = 0; j < k; ++j) {
            fanParent[j] = j;
            const std::uint32_t prev = w0[j].prev & ~detail::kSameFace, next = w0[j].next;
            // A self-pair (v, v) of a degenerate face is no edge (stats.jsonl agrees).
            if (prev != v) nbr.push_back(std::uint64_t{prev} << 33 | std::uint64_t{1} << 32 | j);
            if (next != v) nbr.push_back(std::uint64_t{next} << 33 | j);
        }
        for (std::uint32_t j = 0; j + 1 < k; ++j)
            if (w0[j].prev & detail::kSameFace) fanUnite(j, j + 1);
        detail::sortShort(nbr.data(), nbr.data() + nbr.size());

        for (std::size_t r = 0; r < nbr.size();) {
            const std::uint32_t w = static_cast<std::uint32_t>(nbr[r] >> 33);
            std::uint64_t forward = 0, backward = 0; // v -> w, w -> v
            std::size_t e = r;
            for (; e < nbr.size() && (nbr[e] >> 33) == w; ++e) {
                ((nbr[e] >> 32) & 1) ? ++backward : ++forward;
                // Faces on one edge belong to one fan around each end of it.
                fanUnite(static_cast<std::uint32_t>(nbr[r]), static_cast<std::uint32_t>(nbr[e]));
            }
            r = e;
            if (w < v) continue; // counted at its smaller end
            ++s.edges;
            const std::uint64_t count = forward + backward;
            if (count == 1) {
                ++s.boundaryEdges;
                vertexSets.unite(v, w);
                flags[v] |= kBoundary;
                flags[w] |= kBoundary;
            } else if (count > 2) {
                ++s.nonmanifoldEdges;
            }
            // A directed edge that repeats counts once however often it repeats (stats.jsonl).
            s.inconsistentEdges += (forward > 1) + (backward > 1);
        }

        std::uint32_t fans = 0;
        for (std::uint32_t j = 0; j < k && fans < 2; ++j) fans += fanParent[j] == j;
        if (fans > 1) ++s.nonmanifoldVertices;

        // Duplicate faces: triangle keys are exact; hashed keys are confirmed corner by corner.
        const std::uint32_t f0 = faceStart[v], m = faceStart[v + 1] - faceStart[v];
        if (m < 2) continue;
        keyed.clear();
        for (std::uint32_t i = 0; i < m; ++i) keyed.emplace_back(faceKeys[f0 + i], f0 + i);
        detail::sortShort(keyed.data(), keyed.data() + keyed.size());
        for (std::size_t r = 0; r < m;) {
            std::size_t e = r + 1;
            while (e < m && keyed[e].first == keyed[r].first) ++e;
            if (!(keyed[r].first & detail::kHashedKey)) {
                s.duplicateFaces += e - r - 1;
            } else {
                distinctFaces.clear();
                for (std::size_t i = r; i < e; ++i) {
                    const std::uint32_t g = faceIds[keyed[i].second];
                    sorted.assign(idx + off[g], off[g + 1] - off[g]);
                    bool seen = false;
                    for (const std::uint32_t h : distinctFaces) {
                        candidate.assign(idx + off[h], off[h + 1] - off[h]);
                        if ((seen = candidate.sameVertices(sorted))) break;
                    }
                    if (seen) ++s.duplicateFaces;
                    else distinctFaces.push_back(g);
                }
            }
            r = e;
        }
    }

    for (std::size_t v = 0; v < nv; ++v)
        if ((flags[v] & kBoundary) && vertexSets.isRoot(static_cast<std::uint32_t>(v))) ++s.boundaryLoops;

    s.eulerCharacteristic = static_cast<std::int64_t>(used) - static_cast<std::int64_t>(s.edges) +
                            static_cast<std::int64_t>(nf);
    const bool soup = s.duplicatePositionVertices > 0 || s.nonmanifoldEdges > 0 ||
                      (s.components > 1 && s.boundaryEdges > 0);
    s.kind = soup ? GeometryKind::Soup : GeometryKind::Mesh;
    return s;
}

} // namespace quadcrust::io
