// SPDX-License-Identifier: MPL-2.0
/// @file base_complex.cpp
/// @brief Iso-line tracing from the layout's nodes and the comparison with the layout (see
/// base_complex.h).
#include "layout/base_complex.h"

#include "layout/aligned_param.h"
#include "layout/detail/chart_map.h"
#include "layout/primalize.h"
#include "layout/triangle_mesh_domain.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace quadcrust::layout {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
/// Directions closer than this (radians) round a vertex are one direction (an axis along the
/// edge between two faces is found in both).
constexpr double kSameDirection = 1e-7;
/// A traced line's direction must match one leaving a vertex to this (radians).
constexpr double kDirectionMatch = 1e-4;
/// Where a line crosses an edge this close to an end (fraction of the edge), it passes the
/// vertex: nodes sit on vertices, and the node connection constraints hold to round-off.
constexpr double kAtVertex = 1e-6;

Vec2 sub2(const Vec2& a, const Vec2& b) { return {a[0] - b[0], a[1] - b[1]}; }
double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }
double dot2(const Vec2& a, const Vec2& b) { return a[0] * b[0] + a[1] * b[1]; }
Vec2 axis(int k) { return detail::rotQuarter({1, 0}, k); }
int mod4(int k) { return ((k % 4) + 4) % 4; }

/// The counter-clockwise angle from @p a to @p b in [0, 2π); a hair below 2π counts as 0 (the
/// same direction).
double ccwAngle(const Vec2& a, const Vec2& b)
{
    double t = std::atan2(cross2(a, b), dot2(a, b));
    if (t < 0) t += kTwoPi;
    return t > kTwoPi - kSameDirection ? 0 : t;
}

struct Across {
    std::uint32_t face = kNoIndex;
    std::uint32_t link = kNoIndex;
};

/// The mesh with its map: corners, (u, v) per corner, the face across every edge.
struct Mesh {
    Mesh(const TriangleMeshDomain& d, const AlignedParam& p)
        : d(d), p(p), tri(d.sampleCount()), across(d.sampleCount()), anyFace(d.cellCount(), kNoIndex)
    {
        for (std::uint32_t f = 0; f < tri.size(); ++f) {
            tri[f] = d.sampleCells(f);
            for (std::uint32_t c : tri[f]) anyFace[c] = f;
        }
        for (std::uint32_t f = 0; f < tri.size(); ++f)
            for (std::uint32_t l : d.sampleLinks(f)) {
                const DomainLink& k = d.link(l);
                const std::uint32_t g = k.a == f ? k.b : k.a;
                for (int i = 0; i < 3; ++i)
                    if (d.sampleHasCell(g, tri[f][std::size_t(i)]) && d.sampleHasCell(g, tri[f][std::size_t((i + 1) % 3)]))
                        across[f][std::size_t(i)] = {g, l};
            }
    }
    const Vec2& uv(std::uint32_t f, int corner) const { return p.cornerUV[f][std::size_t(corner)]; }
    int cornerOf(std::uint32_t f, std::uint32_t c) const
    {
        for (int i = 0; i < 3; ++i)
            if (tri[f][std::size_t(i)] == c) return i;
        return -1;
    }
    Vec2 centroid(std::uint32_t f) const
    {
        return {(uv(f, 0)[0] + uv(f, 1)[0] + uv(f, 2)[0]) / 3, (uv(f, 0)[1] + uv(f, 1)[1] + uv(f, 2)[1]) / 3};
    }
    const Vec3& at(std::uint32_t c) const { return d.cell(c).position; }
    const TriangleMeshDomain& d;
    const AlignedParam& p;
    std::vector<std::array<std::uint32_t, 3>> tri;
    std::vector<std::array<Across, 3>> across;
    std::vector<std::uint32_t> anyFace; ///< per vertex: a face round it (kNoIndex: none)
};

/// The faces round a vertex counter-clockwise, each spanning an angle of its own chart, and the
/// axis directions of those charts that leave the vertex, by their angle round it.
struct Fan {
    struct Wedge {
        std::uint32_t face;
        int corner;
        double start, span;
    };
    struct Direction {
        double angle;
        std::uint32_t face;
        int axis; ///< quarter turns from +u in the face's chart
    };
    bool ok = true;     ///< false: a face of non-positive parametric area (a fold) or a non-manifold fan
    bool closed = true; ///< false at a boundary vertex
    double total = 0;
    std::vector<Wedge> wedges;
    std::vector<Direction> directions;

    /// The angle round the vertex of @p dir in the chart of @p face, or NaN if @p face is not in the fan.
    double angleOf(const Mesh& m, std::uint32_t face, const Vec2& dir) const
    {
        for (const Wedge& w : wedges)
            if (w.face == face) {
                const int i = w.corner;
                return w.start + ccwAngle(sub2(m.uv(face, (i + 1) % 3), m.uv(face, i)), dir);
            }
        return std::nan("");
    }
    /// The direction nearest to @p angle (round a closed fan: modulo its total), or −1 if none
    /// is within kDirectionMatch.
    int nearest(double angle) const
    {
        int best = -1;
        double bd = kDirectionMatch;
        for (std::size_t j = 0; j < directions.size(); ++j) {
            double diff = std::abs(directions[j].angle - angle);
            if (closed) diff = std::min(diff, std::abs(total - diff));
            if (diff <= bd) bd = diff, best = int(j);
        }
        return best;
    }
};

Fan fanAt(const Mesh& m, std::uint32_t c, std::uint32_t f0)
{
    Fan fan;
    const std::size_t limit = m.tri.size() + 1;
    // Clockwise (across the edge from c to the next corner) to the boundary or back to f0.
    std::uint32_t first = f0;
    for (std::size_t step = 0;; ++step) {
        if (step > limit) return fan.ok = false, fan;
        const Across prev = m.across[first][std::size_t(m.cornerOf(first, c))];
        if (prev.face == kNoIndex) {
            fan.closed = false;
            break;
        }
        first = prev.face;
        if (first == f0) break;
    }
    std::uint32_t f = first;
    for (std::size_t step = 0;; ++step) {
        if (step > limit) return fan.ok = false, fan;
        const int i = m.cornerOf(f, c);
        const Vec2 a = sub2(m.uv(f, (i + 1) % 3), m.uv(f, i)), b = sub2(m.uv(f, (i + 2) % 3), m.uv(f, i));
        if (!(cross2(a, b) > 0)) fan.ok = false;
        const double span = std::atan2(cross2(a, b), dot2(a, b));
        fan.wedges.push_back({f, i, fan.total, span});
        fan.total += span;
        const Across next = m.across[f][std::size_t((i + 2) % 3)];
        if (next.face == kNoIndex || next.face == first) break;
        f = next.face;
    }
    if (!fan.ok) return fan;
    for (std::size_t w = 0; w < fan.wedges.size(); ++w) {
        const Fan::Wedge& wd = fan.wedges[w];
        const bool lastOfOpen = !fan.closed && w + 1 == fan.wedges.size();
        const Vec2 a = sub2(m.uv(wd.face, (wd.corner + 1) % 3), m.uv(wd.face, wd.corner));
        for (int k = 0; k < 4; ++k) {
            const double alpha = ccwAngle(a, axis(k));
            // Half-open [0, span): an axis along the edge to the next face is that face's (the
            // last face of an open fan also keeps the boundary edge's direction).
            if (alpha < wd.span || (lastOfOpen && alpha <= wd.span + kSameDirection))
                fan.directions.push_back({wd.start + alpha, wd.face, k});
        }
    }
    std::stable_sort(fan.directions.begin(), fan.directions.end(),
                     [](const Fan::Direction& x, const Fan::Direction& y) { return x.angle < y.angle; });
    std::vector<Fan::Direction> merged;
    for (const Fan::Direction& x : fan.directions)
        if (merged.empty() || x.angle - merged.back().angle > kSameDirection) merged.push_back(x);
    if (fan.closed && merged.size() > 1 && fan.total - merged.back().angle + merged.front().angle <= kSameDirection)
        merged.pop_back();
    fan.directions = std::move(merged);
    return fan;
}

/// Where one traced iso-line ended.
struct TraceEnd {
    bool reached = false;
    std::uint32_t node = kNoIndex;
    int direction = -1;  ///< the direction at @c node it arrives by (reversed)
    std::string failure; ///< why it reached no node
    std::vector<Vec3> curve;
    std::size_t faces = 0;
};

/// The layout's nodes on the mesh and their leaving directions.
struct NodeSites {
    std::vector<std::uint32_t> vertexNode; ///< per vertex: the node on it, or kNoIndex
    std::vector<std::uint32_t> faceNode;   ///< per face: the vertexless node at its centroid, or kNoIndex
    /// Per node: the fan of its vertex (directions as the fan's), or for a vertexless node the
    /// four axes of its face's chart at angles k·π/2.
    std::vector<Fan> fan;
};

/// Traces the line from @p x in @p face's chart along axis @p k until it reaches a node.
TraceEnd traceLine(const Mesh& m, const NodeSites& sites, std::uint32_t face, Vec2 x, int k, int fromCorner,
                   std::uint32_t fromFaceNode, const Vec3& start)
{
    TraceEnd out;
    out.curve.push_back(start);
    int enteredEdge = -1;
    const std::size_t limit = 3 * m.tri.size() + 16;
    for (std::size_t step = 0; step < limit; ++step) {
        ++out.faces;
        const Vec2 e = axis(k);
        double size = 0;
        for (int i = 0; i < 3; ++i) {
            const Vec2 dd = sub2(m.uv(face, (i + 1) % 3), m.uv(face, i));
            size = std::max(size, std::sqrt(dot2(dd, dd)));
        }
        const std::uint32_t fn = sites.faceNode[face];
        if (fn != kNoIndex && !(step == 0 && fn == fromFaceNode)) {
            const Vec2 rel = sub2(m.centroid(face), x);
            if (dot2(rel, e) > kAtVertex * size && std::abs(cross2(e, rel)) <= kAtVertex * size) {
                const std::array<std::uint32_t, 3>& t = m.tri[face];
                Vec3 c{};
                for (int q = 0; q < 3; ++q) c[std::size_t(q)] = (m.at(t[0])[std::size_t(q)] + m.at(t[1])[std::size_t(q)] + m.at(t[2])[std::size_t(q)]) / 3;
                out.curve.push_back(c);
                out.reached = true;
                out.node = fn;
                out.direction = mod4(k + 2);
                return out;
            }
        }
        // The edge the line leaves by (the farthest crossing along it).
        int exitEdge = -1;
        double exitT = -1, exitS = 0;
        for (int i = 0; i < 3; ++i) {
            if (i == enteredEdge || (fromCorner >= 0 && (i == fromCorner || i == (fromCorner + 2) % 3))) continue;
            const Vec2& P = m.uv(face, i);
            const Vec2 D = sub2(m.uv(face, (i + 1) % 3), P);
            const double den = cross2(e, D);
            if (!(std::abs(den) > 1e-14 * std::sqrt(dot2(D, D)))) continue; // parallel
            const Vec2 px = sub2(P, x);
            const double t = cross2(px, D) / den, s = cross2(px, e) / den;
            if (s < -kAtVertex || s > 1 + kAtVertex || t < -1e-12 * size) continue;
            if (t > exitT) exitEdge = i, exitT = t, exitS = std::clamp(s, 0.0, 1.0);
        }
        if (exitEdge < 0) {
            out.failure = "lost in face " + std::to_string(face) + " (the map folds there)";
            return out;
        }
        const std::array<std::uint32_t, 3>& t = m.tri[face];
        int atCorner = -1;
        if (exitS <= kAtVertex) atCorner = exitEdge;
        else if (exitS >= 1 - kAtVertex) atCorner = (exitEdge + 1) % 3;
        if (atCorner >= 0) {
            const std::uint32_t w = t[std::size_t(atCorner)];
            out.curve.push_back(m.at(w));
            const Fan fan = sites.vertexNode[w] != kNoIndex ? sites.fan[sites.vertexNode[w]] : fanAt(m, w, face);
            if (!fan.ok) {
                out.failure = "passes vertex " + std::to_string(w) + ", where the map folds";
                return out;
            }
            const double back = fan.angleOf(m, face, axis(k + 2));
            if (sites.vertexNode[w] != kNoIndex) {
                out.direction = fan.nearest(back);
                if (out.direction < 0) {
                    out.failure = "arrives at node " + std::to_string(sites.vertexNode[w]) + " by no iso-line direction";
                    return out;
                }
                out.reached = true;
                out.node = sites.vertexNode[w];
                return out;
            }
            // Straight on: half a turn round the vertex from the way it came.
            double ahead = back + kPi;
            if (fan.closed) {
                if (std::abs(fan.total - kTwoPi) > kDirectionMatch) {
                    out.failure = "passes vertex " + std::to_string(w) + ", a cone that is no node";
                    return out;
                }
                ahead = std::fmod(ahead, fan.total);
            } else if (ahead > fan.total + kDirectionMatch) {
                ahead = back - kPi;
            }
            const int j = fan.nearest(ahead);
            if (j < 0) {
                out.failure = (fan.closed ? "cannot go straight through vertex " : "turns at boundary vertex ") + std::to_string(w);
                return out;
            }
            face = fan.directions[std::size_t(j)].face;
            k = fan.directions[std::size_t(j)].axis;
            fromCorner = m.cornerOf(face, w);
            x = m.uv(face, fromCorner);
            enteredEdge = -1;
            continue;
        }
        const Vec2 P = m.uv(face, exitEdge), Q = m.uv(face, (exitEdge + 1) % 3);
        const Vec2 xe{P[0] + exitS * (Q[0] - P[0]), P[1] + exitS * (Q[1] - P[1])};
        const Vec3 &a = m.at(t[std::size_t(exitEdge)]), &b = m.at(t[std::size_t((exitEdge + 1) % 3)]);
        out.curve.push_back({a[0] + exitS * (b[0] - a[0]), a[1] + exitS * (b[1] - a[1]), a[2] + exitS * (b[2] - a[2])});
        const Across nb = m.across[face][std::size_t(exitEdge)];
        if (nb.face == kNoIndex) {
            out.failure = "reaches the boundary away from a node";
            return out;
        }
        const detail::Rigid T = detail::acrossLink(m.d, m.p, nb.link, face);
        x = T(xe);
        k = mod4(k + T.k);
        enteredEdge = -1;
        for (int j = 0; j < 3; ++j)
            if (m.across[nb.face][std::size_t(j)].link == nb.link) enteredEdge = j;
        fromCorner = -1;
        face = nb.face;
    }
    out.failure = "reaches no node";
    return out;
}

} // namespace

BaseComplex traceBaseComplex(const TriangleMeshDomain& d, const QuadLayoutGraph& g, const AlignedParam& param,
                             const std::vector<std::uint32_t>& nodeCell)
{
    BaseComplex out;
    const auto fail = [&](const std::string& why) {
        if (out.mismatch.empty()) out.mismatch = why;
    };
    const Mesh m(d, param);
    const std::size_t N = g.nodes.size();
    NodeSites sites;
    sites.vertexNode.assign(d.cellCount(), kNoIndex);
    sites.faceNode.assign(d.sampleCount(), kNoIndex);
    sites.fan.resize(N);
    std::vector<Vec3> nodeAt(N);
    for (std::uint32_t n = 0; n < N; ++n) {
        const std::uint32_t c = n < nodeCell.size() ? nodeCell[n] : g.nodes[n].cell;
        const std::uint32_t s = g.nodes[n].sample;
        if (c != kNoIndex) {
            if (sites.vertexNode[c] != kNoIndex) fail("nodes " + std::to_string(sites.vertexNode[c]) + " and " + std::to_string(n) + " share vertex " + std::to_string(c));
            sites.vertexNode[c] = n;
            nodeAt[n] = m.at(c);
            const std::uint32_t f0 = m.anyFace[c];
            if (f0 == kNoIndex) {
                fail("node " + std::to_string(n) + " sits on a vertex without faces");
                continue;
            }
            sites.fan[n] = fanAt(m, c, f0);
            if (!sites.fan[n].ok) fail("the map folds round node " + std::to_string(n));
        } else if (s != kNoIndex) {
            sites.faceNode[s] = n;
            nodeAt[n] = d.frame(s).origin;
            for (int k = 0; k < 4; ++k) sites.fan[n].directions.push_back({k * kPi / 2, s, k});
            sites.fan[n].total = kTwoPi;
        } else {
            fail("node " + std::to_string(n) + " has no face to trace from");
        }
        if (sites.fan[n].directions.size() != g.nodes[n].rotation.size())
            fail("node " + std::to_string(n) + ": " + std::to_string(sites.fan[n].directions.size()) +
                 " iso-line directions leave it, valence " + std::to_string(g.nodes[n].rotation.size()));
    }

    // === One trace per direction leaving a node
    std::vector<TraceEnd> all;
    std::vector<std::size_t> first(N + 1, 0); // node n's traces: all[first[n] .. first[n + 1])
    const auto trace = [&](std::uint32_t n, std::size_t i) -> const TraceEnd& { return all[first[n] + i]; };
    const auto traceCount = [&](std::uint32_t n) { return first[n + 1] - first[n]; };
    for (std::uint32_t n = 0; n < N; ++n) {
        first[n] = all.size();
        first[n + 1] = all.size();
        const Fan& fan = sites.fan[n];
        if (!fan.ok) continue;
        for (const Fan::Direction& dir : fan.directions) {
            const bool atVertex = sites.faceNode[dir.face] != n;
            const int corner = atVertex ? m.cornerOf(dir.face, nodeCell.size() > n ? nodeCell[n] : g.nodes[n].cell) : -1;
            const Vec2 x = atVertex ? m.uv(dir.face, corner) : m.centroid(dir.face);
            all.push_back(traceLine(m, sites, dir.face, x, dir.axis, corner, atVertex ? kNoIndex : n, nodeAt[n]));
            first[n + 1] = all.size();
            const TraceEnd& t = all.back();
            ++out.traces;
            out.crossedFaces += t.faces;
            if (!t.reached) {
                ++out.failedTraces;
            }
        }
    }

    // === One cyclic shift per node maps its directions (counter-clockwise) onto its rotation.
    // From a root's shift, a trace that arrives at the node of its half-arc's other end fixes
    // that node's shift (breadth first); per root the shift that agrees with most traces wins.
    const std::size_t A = g.arcs.size();
    const auto nodeOfHalf = [&](std::uint32_t h) { return g.arcs[h / 2].nodes[h % 2]; };
    std::vector<std::size_t> position(2 * A, 0); // of each half-arc in its node's rotation
    for (const LayoutNode& node : g.nodes)
        for (std::size_t i = 0; i < node.rotation.size(); ++i) position[node.rotation[i]] = i;
    std::vector<char> usable(N, 0);
    for (std::uint32_t n = 0; n < N; ++n)
        usable[n] = sites.fan[n].ok && !g.nodes[n].rotation.empty() && traceCount(n) == g.nodes[n].rotation.size();
    // Index of the direction at node n that half-arc h leaves by, for shift sh.
    const auto directionOf = [&](std::uint32_t n, std::uint32_t h, int sh) {
        const std::size_t v = g.nodes[n].rotation.size();
        return (position[h] + v - std::size_t(sh) % v) % v;
    };
    std::vector<int> shift(N, -1);
    for (std::uint32_t root = 0; root < N; ++root) {
        if (shift[root] >= 0 || !usable[root]) continue;
        std::vector<int> best;
        std::size_t bestAgree = 0;
        for (int s0 = 0; s0 < int(g.nodes[root].rotation.size()); ++s0) {
            std::vector<int> sh = shift;
            sh[root] = s0;
            std::size_t agree = 0;
            std::deque<std::uint32_t> queue{root};
            while (!queue.empty()) {
                const std::uint32_t n = queue.front();
                queue.pop_front();
                const std::vector<std::uint32_t>& rot = g.nodes[n].rotation;
                for (std::size_t i = 0; i < rot.size(); ++i) {
                    const std::uint32_t h = rot[(i + std::size_t(sh[n])) % rot.size()], other = h ^ 1u;
                    const TraceEnd& t = trace(n, i);
                    if (!t.reached || t.node != nodeOfHalf(other) || !usable[t.node]) continue;
                    const std::size_t vm = g.nodes[t.node].rotation.size();
                    const int sm = int((position[other] + vm - std::size_t(t.direction)) % vm);
                    if (sh[t.node] < 0) {
                        sh[t.node] = sm;
                        queue.push_back(t.node);
                    }
                    agree += sh[t.node] == sm;
                }
            }
            if (best.empty() || agree > bestAgree) best = std::move(sh), bestAgree = agree;
        }
        shift = std::move(best);
    }

    // === Arcs whose iso-lines from both ends reach the other end by the arc's direction there
    out.arcCurves.assign(A, {});
    for (std::uint32_t a = 0; a < A; ++a) {
        const std::array<std::uint32_t, 2>& ends = g.arcs[a].nodes;
        bool ok = shift[ends[0]] >= 0 && shift[ends[1]] >= 0;
        std::string why = ok ? "" : "a fold at one of its nodes";
        for (std::uint32_t side = 0; side < 2 && ok; ++side) {
            const std::uint32_t n = ends[side], m = ends[1 - side], h = 2 * a + side;
            const TraceEnd& t = trace(n, directionOf(n, h, shift[n]));
            if (!t.reached || t.node != m || std::size_t(t.direction) != directionOf(m, h ^ 1u, shift[m])) {
                ok = false;
                why = "its iso-line from node " + std::to_string(n) +
                      (!t.reached ? " " + t.failure
                                  : t.node != m ? " reaches node " + std::to_string(t.node)
                                                : " comes back to it by another direction");
            }
        }
        if (!ok) {
            fail("arc " + std::to_string(a) + " (nodes " + std::to_string(ends[0]) + ", " + std::to_string(ends[1]) + "): " + why);
            continue;
        }
        ++out.matchedArcs;
        out.arcCurves[a] = trace(ends[0], directionOf(ends[0], 2 * a, shift[ends[0]])).curve;
    }
    out.matchesLayout = out.mismatch.empty() && out.matchedArcs == A;
    return out;
}

} // namespace quadcrust::layout
