// SPDX-License-Identifier: MPL-2.0
/// @file curvature.cpp
/// @brief Least-squares shape-operator fit per sample over a link neighbourhood.
#include "layout/curvature.h"

#include "io/errors.h"
#include "io/progress.h"
#include "layout/detail/vec.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace quadcrust::layout {

namespace {

/// Collects the neighbourhood of sample @p s: breadth-first through links, keeping samples
/// within @p radius of s (radius 0: exactly two hops). Direct neighbours are always kept so
/// that coarse meshes still get a fit.
void gather(const SurfaceDomain& d, std::uint32_t s, double radius, std::vector<std::uint32_t>& out,
            std::vector<std::uint32_t>& stamp, std::uint32_t mark)
{
    out.clear();
    out.push_back(s);
    stamp[s] = mark;
    const Vec3& o = d.frame(s).origin;
    std::size_t head = 0;
    std::size_t levelEnd = 1;
    int hop = 0;
    while (head < out.size()) {
        if (head == levelEnd) {
            ++hop;
            levelEnd = out.size();
        }
        if (radius <= 0 && hop >= 2) break;
        const std::uint32_t u = out[head++];
        for (std::uint32_t l : d.sampleLinks(u)) {
            const DomainLink& k = d.link(l);
            const std::uint32_t v = k.a == u ? k.b : k.a;
            if (stamp[v] == mark) continue;
            if (radius > 0 && hop >= 1 && detail::norm(detail::sub(d.frame(v).origin, o)) > radius)
                continue;
            stamp[v] = mark;
            out.push_back(v);
        }
    }
}

SampleCurvature fit(const SurfaceDomain& d, std::uint32_t s, const std::vector<std::uint32_t>& nb)
{
    // Normal-cycle estimator [CSM03], as used by [BZK09]: every link crossing a crease of
    // signed dihedral angle β and width w adds β·w·t tᵀ (t the crease direction), averaged
    // over the neighbourhood's area. A link counts half for each of its samples inside the
    // neighbourhood, i.e. by the part of it the neighbourhood covers.
    double T[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    double area = 0;
    for (std::uint32_t u : nb) {
        area += d.sampleArea(u);
        for (std::uint32_t l : d.sampleLinks(u)) {
            const DomainLink& k = d.link(l);
            const TangentFrame &fa = d.frame(k.a), &fb = d.frame(k.b);
            const Vec3 c = detail::cross(fa.normal, fb.normal);
            const double sn = detail::norm(c);
            if (sn <= 0) continue;
            double beta = std::atan2(sn, detail::dot(fa.normal, fb.normal));
            // Normals that spread apart along the link mean a convex crease.
            if (detail::dot(detail::sub(fb.normal, fa.normal), detail::sub(fb.origin, fa.origin)) < 0)
                beta = -beta;
            const Vec3 t = detail::scale(c, 1 / sn);
            const double w = 0.5 * beta * k.width;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) T[i][j] += w * t[i] * t[j];
        }
    }
    SampleCurvature out;
    if (!(area > 0)) return out;
    const TangentFrame& f = d.frame(s);
    auto quad = [&](const Vec3& x, const Vec3& y) {
        double q = 0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) q += x[i] * T[i][j] * y[j];
        return q / area;
    };
    const double a = quad(f.e1, f.e1), b = quad(f.e1, f.e2), c = quad(f.e2, f.e2);
    const double m = 0.5 * (a + c), h = std::hypot(0.5 * (a - c), b);
    // The crease tensor's dominant eigenvector runs along the creases, i.e. along the
    // direction of least curvature: the curvature it measures belongs to the perpendicular.
    out.kMax = m + h;
    out.kMin = m - h;
    out.maxAngle = wrapAngle(0.5 * std::atan2(2 * b, a - c) + M_PI / 2);
    out.reliable = nb.size() > 1;
    return out;
}

} // namespace

CurvatureField estimateCurvature(const SurfaceDomain& d, const CurvatureOptions& opts)
{
    if (!(opts.integrationRadius >= 0) || !std::isfinite(opts.integrationRadius))
        throw InputError("", "curvature: integration radius must be finite and >= 0, got " +
                                 std::to_string(opts.integrationRadius));
    if (!(opts.anisotropyThreshold >= 0) || !std::isfinite(opts.anisotropyThreshold))
        throw InputError("", "curvature: anisotropy threshold must be finite and >= 0, got " +
                                 std::to_string(opts.anisotropyThreshold));
    const std::size_t n = d.sampleCount();
    CurvatureField out;
    out.samples.resize(n);
    double meanLink = 0;
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) meanLink += d.link(l).length;
    if (d.linkCount()) meanLink /= double(d.linkCount());
    out.radius = opts.integrationRadius > 0 ? opts.integrationRadius : 2 * meanLink;

    quadcrust::detail::ProgressPhase phase(opts.progress, "curvature", 0);
    struct Scratch {
        std::vector<std::uint32_t> nb, stamp;
        std::uint32_t mark = 0;
    };
    tbb::enumerable_thread_specific<Scratch> scratch;
    // Each sample's result depends only on its own neighbourhood, so any thread count gives
    // bit-identical results.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const auto& range) {
        Scratch& sc = scratch.local();
        if (sc.stamp.size() != n) sc.stamp.assign(n, 0);
        for (std::size_t s = range.begin(); s != range.end(); ++s) {
            gather(d, std::uint32_t(s), opts.integrationRadius, sc.nb, sc.stamp, ++sc.mark);
            const auto& nb = sc.nb;
            SampleCurvature c = fit(d, std::uint32_t(s), nb);
            c.anisotropy = std::abs(c.kMax - c.kMin) * out.radius;
            c.reliable = c.reliable && c.anisotropy >= opts.anisotropyThreshold;
            out.samples[s] = c;
        }
    });
    for (const auto& c : out.samples) out.reliableCount += c.reliable;
    return out;
}

} // namespace quadcrust::layout
