// SPDX-License-Identifier: MPL-2.0
/// @file refinement.cpp
/// @brief 1-to-4 refinement with the cross field carried over (see the header).
#include "layout/refinement.h"

#include "io/errors.h"
#include "io/raw_geometry.h"
#include "layout/detail/vec.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

namespace quadcrust::layout {

namespace {

std::uint64_t pairKey(std::uint32_t a, std::uint32_t b)
{
    return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
}

} // namespace

RefinedDomain refineForLayout(const TriangleMeshDomain& domain, const CrossField& field,
                              const std::vector<Singularity>& singularities)
{
    const std::size_t ns = domain.sampleCount(), nc = domain.cellCount(), nl = domain.linkCount();
    if (field.theta.size() != ns || field.periodJump.size() != nl)
        throw InputError("", "refine for layout: the field has " + std::to_string(field.theta.size()) + " angles and " +
                                 std::to_string(field.periodJump.size()) + " period jumps for " +
                                 std::to_string(ns) + " samples and " + std::to_string(nl) + " links");
    for (const Singularity& s : singularities)
        if (s.cell >= nc)
            throw InputError("", "refine for layout: singularity cell " + std::to_string(s.cell) + " out of range");

    // === Geometry: the cells first (vertex c = cell c), then one midpoint per edge in the
    // order edges are first met, then four children per sample (corner children, then middle).
    io::RawGeometry g;
    g.positions.reserve(nc + ns * 3 / 2 + 1);
    for (std::uint32_t c = 0; c < nc; ++c) g.positions.push_back(domain.cell(c).position);
    std::unordered_map<std::uint64_t, std::uint32_t> midpoint;
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
        const auto [it, fresh] = midpoint.emplace(pairKey(a, b), std::uint32_t(g.positions.size()));
        if (fresh) {
            const Vec3 &p = g.positions[a], &q = g.positions[b];
            g.positions.push_back({(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2});
        }
        return it->second;
    };
    for (std::uint32_t s = 0; s < ns; ++s) {
        const auto [a, b, c] = domain.sampleCells(s);
        const std::uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
        g.addTriangle(a, ab, ca);
        g.addTriangle(ab, b, bc);
        g.addTriangle(ca, bc, c);
        g.addTriangle(ab, bc, ca);
    }
    g.fileFaces = g.faceCount();

    RefinedDomain out;
    auto refined = std::make_shared<TriangleMeshDomain>(g);
    const TriangleMeshDomain& r = *refined;
    out.domain = refined;

    // === Samples: each child keeps its parent's cross as 3D directions.
    const std::size_t rs = r.sampleCount(), rl = r.linkCount();
    out.parentSample.resize(rs);
    CrossField& f = out.field;
    f.theta.resize(rs);
    f.constraint.resize(rs);
    f.target.resize(rs);
    f.alignTurns.resize(rs);
    f.gaugeFixed.resize(rs);
    for (std::uint32_t s = 0; s < rs; ++s) {
        const std::uint32_t p = r.sampleFace(s) / 4;
        out.parentSample[s] = p;
        const TangentFrame &pf = domain.frame(p), &cf = r.frame(s);
        const Vec3 u = directionInFrame(pf, field.theta[p]);
        f.theta[s] = std::atan2(detail::dot(u, cf.e2), detail::dot(u, cf.e1));
        const double shift = f.theta[s] - field.theta[p]; // frame change, parent to child
        // A field built by hand (tests) may leave the constraint arrays empty.
        f.constraint[s] = p < field.constraint.size() ? field.constraint[p] : CrossConstraint::Free;
        f.target[s] = p < field.target.size() ? field.target[p] + shift : 0;
        f.alignTurns[s] = p < field.alignTurns.size() ? field.alignTurns[p] : 0;
        f.gaugeFixed[s] = p < field.gaugeFixed.size() ? field.gaugeFixed[p] : 0;
    }

    // === Links: the jump that reproduces the parent's residual (0 inside a parent face).
    std::unordered_map<std::uint64_t, std::uint32_t> parentLink;
    for (std::uint32_t l = 0; l < nl; ++l) parentLink.emplace(pairKey(domain.link(l).a, domain.link(l).b), l);
    f.periodJump.resize(rl);
    f.treeLink.assign(rl, 0);
    for (std::uint32_t l = 0; l < rl; ++l) {
        const DomainLink& k = r.link(l);
        const std::uint32_t pa = out.parentSample[k.a], pb = out.parentSample[k.b];
        double want = 0;
        if (pa != pb) {
            const auto it = parentLink.find(pairKey(pa, pb));
            if (it != parentLink.end()) {
                const double res = linkResidual(domain, field, it->second);
                want = domain.link(it->second).a == pa ? res : -res;
            }
        }
        const double have = f.theta[k.a] + k.transport - f.theta[k.b];
        f.periodJump[l] = int(std::lround((want - have) / (M_PI / 2)));
    }
    f.smoothnessEnergy = 0;
    for (std::uint32_t l = 0; l < rl; ++l) {
        const double res = linkResidual(r, f, l);
        f.smoothnessEnergy += r.link(l).weight * res * res;
    }
    f.integerVariables = field.integerVariables;
    f.solves = field.solves;

    // === Singularities: the same points, cells of the refined mesh.
    std::vector<std::uint32_t> vertexCell(g.vertexCount(), kNoIndex);
    for (std::uint32_t c = 0; c < r.cellCount(); ++c) vertexCell[r.cellVertex(c)] = c;
    out.cellOfParentCell.assign(vertexCell.begin(), vertexCell.begin() + long(nc));
    out.singularities = singularities;
    for (Singularity& s : out.singularities) s.cell = out.cellOfParentCell[s.cell];
    return out;
}

} // namespace quadcrust::layout
