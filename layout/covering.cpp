// SPDX-License-Identifier: MPL-2.0
/// @file covering.cpp
/// @brief Branched coverings M4 / M2 from period jumps [KNP07]: components by a breadth-first
/// search over lifted links, branches over cells by union–find over each cell's cycle.
#include "layout/covering.h"

#include "io/errors.h"
#include "layout/cross_field.h"
#include "layout/triangle_mesh_domain.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <string>

namespace quadcrust::layout {

namespace {

std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

} // namespace

BranchedCovering::BranchedCovering(const SurfaceDomain& d, const CrossField& f, int sheets)
    : mDomain(&d), mField(&f), mSheets(sheets), mSampleCount(d.sampleCount())
{
    if (sheets != 2 && sheets != 4)
        throw InputError("", "branched covering: sheets must be 2 or 4, got " + std::to_string(sheets));
    if (f.theta.size() != d.sampleCount() || f.periodJump.size() != d.linkCount())
        throw InputError("", "branched covering: the field has " + std::to_string(f.theta.size()) +
                                 " angles and " + std::to_string(f.periodJump.size()) +
                                 " period jumps for " + std::to_string(d.sampleCount()) +
                                 " samples and " + std::to_string(d.linkCount()) + " links");
    const std::uint32_t n = std::uint32_t(sheets);
    const std::size_t nls = liftedSampleCount();

    // === Components: breadth-first search over lifted links (ids ascending: deterministic).
    mComponent.assign(nls, kNoIndex);
    std::vector<std::uint32_t> queue;
    queue.reserve(nls);
    for (std::uint32_t seed = 0; seed < nls; ++seed) {
        if (mComponent[seed] != kNoIndex) continue;
        const std::uint32_t comp = std::uint32_t(mComponentCount++);
        mComponent[seed] = comp;
        queue.assign(1, seed);
        for (std::size_t head = 0; head < queue.size(); ++head) {
            const std::uint32_t ls = queue[head];
            for (std::uint32_t l : d.sampleLinks(sampleOf(ls))) {
                const std::uint32_t next = step(ls, l);
                if (mComponent[next] != kNoIndex) continue;
                mComponent[next] = comp;
                queue.push_back(next);
            }
        }
    }

    // === Branches over each cell: union–find of (ring sample, sheet) along the cycle's links.
    const std::size_t nc = d.cellCount();
    mRingBegin.assign(nc + 1, 0);
    mCellLiftedBegin.assign(nc + 1, 0);
    mMonodromy.assign(nc, 0);
    std::vector<std::uint32_t> ring, parent;
    for (std::uint32_t c = 0; c < nc; ++c) {
        const DomainCell& cell = d.cell(c);
        ring.clear();
        for (const CellStep& st : cell.cycle) {
            ring.push_back(d.link(st.link).a);
            ring.push_back(d.link(st.link).b);
        }
        std::sort(ring.begin(), ring.end());
        ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
        auto ringPos = [&](std::uint32_t s) {
            return std::uint32_t(std::lower_bound(ring.begin(), ring.end(), s) - ring.begin());
        };
        parent.resize(ring.size() * n);
        std::iota(parent.begin(), parent.end(), 0u);
        for (const CellStep& st : cell.cycle) {
            const DomainLink& k = d.link(st.link);
            const std::uint32_t pa = ringPos(k.a), pb = ringPos(k.b);
            for (int i = 0; i < sheets; ++i) {
                const int j = stepSheet(st.link, k.a, i);
                const std::uint32_t x = findRoot(parent, pa * n + std::uint32_t(i));
                const std::uint32_t y = findRoot(parent, pb * n + std::uint32_t(j));
                if (x != y) parent[std::max(x, y)] = std::min(x, y);
            }
        }
        // Lifted cells numbered in order of their smallest member.
        const std::uint32_t first = std::uint32_t(mLiftedCellCell.size());
        std::vector<std::uint32_t> id(parent.size(), kNoIndex);
        for (std::uint32_t m = 0; m < parent.size(); ++m) {
            const std::uint32_t r = findRoot(parent, m);
            if (id[r] == kNoIndex) {
                id[r] = std::uint32_t(mLiftedCellCell.size());
                mLiftedCellCell.push_back(c);
                mRamification.push_back(0);
            }
            mRingLifted.push_back(id[r]);
            ++mRamification[id[r]];
        }
        for (std::uint32_t lc = first; lc < mLiftedCellCell.size(); ++lc)
            mRamification[lc] /= std::max<int>(1, int(ring.size()));
        mRingSample.insert(mRingSample.end(), ring.begin(), ring.end());
        mRingBegin[c + 1] = std::uint32_t(mRingSample.size());
        mCellLiftedBegin[c + 1] = std::uint32_t(mLiftedCellCell.size());

        // Monodromy: the sheet of a walk once round the closed cycle.
        if (!cell.boundary && !cell.cycle.empty()) {
            const DomainLink& k0 = d.link(cell.cycle.front().link);
            std::uint32_t at = cell.cycle.front().forward ? k0.a : k0.b;
            const std::uint32_t start = at;
            int sheet = 0;
            for (const CellStep& st : cell.cycle) {
                const DomainLink& k = d.link(st.link);
                assert(at == (st.forward ? k.a : k.b));
                sheet = stepSheet(st.link, at, sheet);
                at = st.forward ? k.b : k.a;
            }
            (void)start;
            assert(at == start);
            mMonodromy[c] = wrapSheet(sheet);
        }
    }

    // === Riemann–Hurwitz.
    mEuler = long(sheets) * d.eulerCharacteristic();
    for (int e : mRamification) mEuler -= e - 1;
}

double BranchedCovering::angle(std::uint32_t ls) const
{
    return mField->theta[sampleOf(ls)] + sheetOf(ls) * (M_PI / 2);
}

Vec3 BranchedCovering::direction(std::uint32_t ls) const
{
    return directionInFrame(mDomain->frame(sampleOf(ls)), angle(ls));
}

int BranchedCovering::stepSheet(std::uint32_t link, std::uint32_t from, int sheet) const
{
    const DomainLink& k = mDomain->link(link);
    const int jump = mField->periodJump[link];
    assert(from == k.a || from == k.b);
    return wrapSheet(from == k.a ? sheet - jump : sheet + jump);
}

std::uint32_t BranchedCovering::step(std::uint32_t ls, std::uint32_t link) const
{
    const DomainLink& k = mDomain->link(link);
    const std::uint32_t s = sampleOf(ls);
    return liftedSample(s == k.a ? k.b : k.a, stepSheet(link, s, sheetOf(ls)));
}

std::uint32_t BranchedCovering::liftedCell(std::uint32_t cell, std::uint32_t ls) const
{
    const auto b = mRingSample.begin() + mRingBegin[cell], e = mRingSample.begin() + mRingBegin[cell + 1];
    const auto it = std::lower_bound(b, e, sampleOf(ls));
    if (it == e || *it != sampleOf(ls)) return kNoIndex;
    const std::size_t pos = std::size_t(it - mRingSample.begin());
    return mRingLifted[pos * std::size_t(mSheets) + std::size_t(sheetOf(ls))];
}

std::uint32_t BranchedCovering::deckCell(std::uint32_t lc, int turns) const
{
    const std::uint32_t c = mLiftedCellCell[lc];
    for (std::uint32_t p = mRingBegin[c]; p < mRingBegin[c + 1]; ++p)
        for (int i = 0; i < mSheets; ++i)
            if (mRingLifted[std::size_t(p) * std::size_t(mSheets) + std::size_t(i)] == lc)
                return liftedCell(c, liftedSample(mRingSample[p], i + turns));
    return kNoIndex;
}

LiftedTriangleMesh liftTriangleMesh(const TriangleMeshDomain& d, const BranchedCovering& cov)
{
    if (&cov.domain() != static_cast<const SurfaceDomain*>(&d))
        throw InputError("", "liftTriangleMesh: the covering was built on another domain");
    LiftedTriangleMesh m;
    const std::size_t nlc = cov.liftedCellCount();
    m.vertexCell.resize(nlc);
    m.vertexLiftedCell.resize(nlc);
    m.vertexRamification.resize(nlc);
    m.geometry.positions.resize(nlc);
    for (std::uint32_t lc = 0; lc < nlc; ++lc) {
        m.vertexCell[lc] = cov.cellOf(lc);
        m.vertexLiftedCell[lc] = lc;
        m.vertexRamification[lc] = cov.ramification(lc);
        m.geometry.positions[lc] = d.cell(cov.cellOf(lc)).position;
    }
    // A cell whose triangle is not on its cycle (a boundary vertex with one triangle) is not
    // branched: each lifted triangle gets a copy of its own.
    for (std::uint32_t ls = 0; ls < cov.liftedSampleCount(); ++ls) {
        const auto corners = d.sampleCells(cov.sampleOf(ls));
        std::array<std::uint32_t, 3> v{};
        for (int k = 0; k < 3; ++k) {
            v[k] = cov.liftedCell(corners[k], ls);
            if (v[k] == kNoIndex) {
                v[k] = std::uint32_t(m.geometry.positions.size());
                m.geometry.positions.push_back(d.cell(corners[k]).position);
                m.vertexCell.push_back(corners[k]);
                m.vertexLiftedCell.push_back(kNoIndex);
                m.vertexRamification.push_back(1);
            }
        }
        m.geometry.addTriangle(v[0], v[1], v[2]);
    }
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        const auto& c = d.link(l).cells;
        if (c[0] != kNoIndex && c[1] != kNoIndex && cov.monodromy(c[0]) != 0 && cov.monodromy(c[1]) != 0)
            ++m.adjacentBranchEdges;
    }
    m.geometry.fileFaces = m.geometry.faceCount();
    m.geometry.sourcePath = "(covering)";
    return m;
}

} // namespace quadcrust::layout
