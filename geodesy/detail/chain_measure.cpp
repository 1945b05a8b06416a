// SPDX-License-Identifier: MPL-2.0
/// @file chain_measure.cpp
/// @brief Per-half-edge metric data for the STVD chain measurement.
#include "geodesy/detail/chain_measure.h"

namespace quadcrust::geodesy::detail {

SlotMetric::SlotMetric(const SurfaceNorm& n) : mesh(n.mesh()), norm(n)
{
    const std::size_t ns = mesh.slotCount();
    weight.resize(ns);
    length.resize(ns);
    Sym3 probe;
    riemannian = mesh.edgeCount() == 0 || norm.edgeTensor(0, probe);
    if (riemannian) frameTensor.resize(ns);
    else {
        frameT.resize(ns);
        frameB.resize(ns);
    }
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v)
        for (std::uint32_t s = mesh.slotBegin(v); s < mesh.slotEnd(v); ++s) {
            const std::uint32_t e = mesh.slotEdge(s);
            const Vec3 d = mesh.position(mesh.slotTarget(s)) - mesh.position(v);
            const double l = geodesy::norm(d);
            const Vec3 T = normalized(d), B = cross(mesh.edgeNormal(e), T);
            length[s] = l;
            weight[s] = norm.edgeNorm(e, d);
            if (riemannian) {
                Sym3 g;
                norm.edgeTensor(e, g);
                // Bilinear form xᵀGy from the packed symmetric tensor.
                auto form = [&g](const Vec3& x, const Vec3& y) {
                    return g[0] * x[0] * y[0] + g[3] * x[1] * y[1] + g[5] * x[2] * y[2] +
                           g[1] * (x[0] * y[1] + x[1] * y[0]) + g[2] * (x[0] * y[2] + x[2] * y[0]) +
                           g[4] * (x[1] * y[2] + x[2] * y[1]);
                };
                frameTensor[s] = {form(T, T), form(T, B), form(B, B)};
            } else {
                frameT[s] = T;
                frameB[s] = B;
            }
        }
}

} // namespace quadcrust::geodesy::detail
