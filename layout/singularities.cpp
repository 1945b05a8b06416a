// SPDX-License-Identifier: MPL-2.0
/// @file singularities.cpp
/// @brief Cell indices from period jumps, and the two corrections of thesis 4.2.1 / 4.4.
///
/// Changing the jump of link l by δ adds δ quarters to the index of cells[0] and removes δ
/// from cells[1], and nothing else: that is how singularities are moved, split and merged
/// without touching Poincaré–Hopf.
#include "layout/singularities.h"

#include <algorithm>
#include <cmath>

namespace quadcrust::layout {

namespace {

constexpr double kQuarter = M_PI / 2;

/// Moves one quarter of index from cell @p from to the other cell of link @p l.
void moveQuarter(const SurfaceDomain& d, CrossField& f, std::uint32_t l, std::uint32_t from)
{
    f.periodJump[l] += d.link(l).cells[0] == from ? -1 : 1;
}

} // namespace

std::vector<int> cellIndices(const SurfaceDomain& d, const CrossField& f, double* connectionError)
{
    std::vector<int> q(d.cellCount(), 0);
    double worst = 0;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        const DomainCell& cell = d.cell(c);
        if (cell.boundary) continue;
        double geo = cell.angleDefect;
        int jumps = 0;
        for (const CellStep& st : cell.cycle) {
            const DomainLink& k = d.link(st.link);
            geo += st.forward ? k.transport : -k.transport;
            jumps += st.forward ? f.periodJump[st.link] : -f.periodJump[st.link];
        }
        // The geometric part is an exact multiple of 2π (the cycle undoes the curvature it
        // encloses); rounding it separately keeps the integer sums exact.
        const double turns = geo / kQuarter;
        const long r = std::lround(turns / 4) * 4;
        worst = std::max(worst, std::abs(geo - double(r) * kQuarter));
        q[c] = int(r) + jumps;
    }
    if (connectionError) *connectionError = worst;
    return q;
}

std::vector<int> boundaryCellIndices(const SurfaceDomain& d, const CrossField& f, double* roundingError)
{
    std::vector<int> q(d.cellCount(), 0);
    double worst = 0;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        const DomainCell& cell = d.cell(c);
        if (!cell.boundary) continue;
        double x = cell.angleDefect;
        for (const CellStep& st : cell.cycle) {
            const double r = linkResidual(d, f, st.link);
            x += st.forward ? r : -r;
        }
        const long k = std::lround(x / kQuarter);
        worst = std::max(worst, std::abs(x - double(k) * kQuarter));
        q[c] = int(k);
    }
    if (roundingError) *roundingError = worst;
    return q;
}

SingularityReport findSingularities(const SurfaceDomain& d, CrossField& f,
                                    const CrossFieldOptions& fieldOpts, const SingularityOptions& opts)
{
    SingularityReport rep;
    rep.eulerCharacteristic = d.eulerCharacteristic();
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) rep.closed = rep.closed && !d.cell(c).boundary;
    bool edited = false;
    std::vector<int> q = cellIndices(d, f, &rep.connectionError);

    // === Split index ≥ 1 (valence ≤ 0 is not a node a layout can have): hand quarters to
    // neighbours across the cell's links, keeping one for the cell itself. Negative
    // neighbours come first in effect: a quarter given to them cancels a singularity.
    if (opts.splitHighIndex)
        for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
            if (d.cell(c).boundary || q[c] < 4) continue;
            for (const CellStep& st : d.cell(c).cycle) {
                if (q[c] <= 1) break;
                const auto& cells = d.link(st.link).cells;
                const std::uint32_t other = cells[0] == c ? cells[1] : cells[0];
                if (other == kNoIndex || d.cell(other).boundary || q[other] > 0) continue;
                moveQuarter(d, f, st.link, c);
                --q[c];
                ++q[other];
                ++rep.splitNodes;
                edited = true;
            }
        }

    // === Genus-1 valence-3/5 pair: move the +1/4 onto the −1/4 along a shortest cell path.
    if (opts.mergeGenus1Pair && rep.closed && rep.eulerCharacteristic == 0) {
        std::vector<std::uint32_t> irregular;
        for (std::uint32_t c = 0; c < d.cellCount(); ++c)
            if (q[c] != 0) irregular.push_back(c);
        if (irregular.size() == 2 && q[irregular[0]] + q[irregular[1]] == 0 &&
            std::abs(q[irregular[0]]) == 1) {
            const std::uint32_t pos = q[irregular[0]] > 0 ? irregular[0] : irregular[1];
            const std::uint32_t neg = pos == irregular[0] ? irregular[1] : irregular[0];
            const auto path = d.cellPath(pos, neg);
            if (!path.empty()) {
                std::uint32_t at = pos;
                for (const CellStep& st : path) {
                    moveQuarter(d, f, st.link, at);
                    const auto& cells = d.link(st.link).cells;
                    at = st.forward ? cells[1] : cells[0];
                }
                rep.mergedGenus1Pair = true;
                edited = true;
            }
        }
    }

    if (edited) {
        resolveAngles(d, f, fieldOpts);
        q = cellIndices(d, f);
    }
    rep.cellIndexQuarters = q;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        if (d.cell(c).boundary) continue;
        rep.indexSumQuarters += q[c];
        if (q[c] == 0) continue;
        Singularity s;
        s.cell = c;
        s.position = d.cell(c).position;
        s.indexQuarters = q[c];
        s.valence = 4 - q[c];
        rep.nodes.push_back(s);
    }
    const std::vector<int> qb = boundaryCellIndices(d, f, &rep.boundaryRoundingError);
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        if (!d.cell(c).boundary || qb[c] == 0) continue;
        rep.boundaryIndexSumQuarters += qb[c];
        Singularity s;
        s.cell = c;
        s.position = d.cell(c).position;
        s.indexQuarters = qb[c];
        s.valence = 2 - qb[c];
        rep.boundaryNodes.push_back(s);
    }
    return rep;
}

} // namespace quadcrust::layout
