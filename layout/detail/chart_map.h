// SPDX-License-Identifier: MPL-2.0
/// @file chart_map.h
/// @brief Rigid maps between the sample charts of an AlignedParam: x ↦ R(k·π/2)·x + t, the
/// transitions across cut links and their compositions (shared by the quad extraction and the
/// base complex tracer).
#pragma once

#include "layout/aligned_param.h"
#include "layout/surface_domain.h"

#include <cstdint>

namespace quadcrust::layout::detail {

/// @p x turned by @p q quarter turns counter-clockwise.
inline Vec2 rotQuarter(const Vec2& x, int q)
{
    switch (((q % 4) + 4) % 4) {
    case 0: return x;
    case 1: return {-x[1], x[0]};
    case 2: return {-x[0], -x[1]};
    default: return {x[1], -x[0]};
    }
}

/// A rigid chart map x ↦ R(k·π/2)·x + t.
struct Rigid {
    int k = 0;
    Vec2 t{0, 0};
    Vec2 operator()(const Vec2& x) const
    {
        const Vec2 r = rotQuarter(x, k);
        return {r[0] + t[0], r[1] + t[1]};
    }
};

/// f ∘ g.
inline Rigid compose(const Rigid& f, const Rigid& g)
{
    const Vec2 r = rotQuarter(g.t, f.k);
    return {f.k + g.k, {r[0] + f.t[0], r[1] + f.t[1]}};
}

/// The map from the chart of sample @p from into the chart of the other sample of link @p l.
inline Rigid acrossLink(const SurfaceDomain& d, const AlignedParam& p, std::uint32_t l, std::uint32_t from)
{
    if (!p.cutLink[l]) return {};
    const int q = p.transitionTurns[l];
    if (d.link(l).a == from) return {q, p.translation[l]};
    const Vec2 t = rotQuarter(p.translation[l], -q); // inverse of x ↦ R(q)x + t
    return {-q, {-t[0], -t[1]}};
}

} // namespace quadcrust::layout::detail
