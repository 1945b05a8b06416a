// SPDX-License-Identifier: MPL-2.0
/// @file render.cpp
/// @brief Orthographic z-buffer rasteriser with 2× supersampling.
///
/// Written by hand because none of the project's dependencies renders off-screen without a
/// display or GPU (PCL's and OpenVDB's viewers need OpenGL); previews must work on servers.
#include "tools/render.h"

#include "geodesy/vec3.h"
#include "io/image.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace quadcrust::tools {

namespace {

using geodesy::Vec3;
using geodesy::cross;
using geodesy::dot;
using geodesy::normalized;
using geodesy::norm;
Vec3 sub(const Vec3& a, const Vec3& b) { return geodesy::operator-(a, b); }

/// Perceptually ordered blue → teal → yellow → red ramp for scalars in [0, 1].
std::array<double, 3> colorMap(double t)
{
    static const std::array<std::array<double, 3>, 5> stops{{{0.23, 0.30, 0.75},
                                                             {0.27, 0.62, 0.78},
                                                             {0.55, 0.80, 0.45},
                                                             {0.96, 0.80, 0.30},
                                                             {0.80, 0.22, 0.20}}};
    t = std::clamp(t, 0.0, 1.0) * (stops.size() - 1);
    const std::size_t i = std::min<std::size_t>(std::size_t(t), stops.size() - 2);
    const double f = t - double(i);
    std::array<double, 3> c{};
    for (int k = 0; k < 3; ++k) c[k] = stops[i][k] * (1 - f) + stops[i + 1][k] * f;
    return c;
}

struct Canvas {
    int w, h;
    std::vector<float> depth;            // larger = closer
    std::vector<std::array<float, 3>> rgb;
    Canvas(int w_, int h_)
        : w(w_), h(h_), depth(std::size_t(w_) * h_, -std::numeric_limits<float>::infinity()),
          rgb(std::size_t(w_) * h_, {1.f, 1.f, 1.f})
    {}
    void plot(int x, int y, float z, const std::array<double, 3>& c)
    {
        if (x < 0 || y < 0 || x >= w || y >= h) return;
        const std::size_t i = std::size_t(y) * w + x;
        if (z <= depth[i]) return;
        depth[i] = z;
        rgb[i] = {float(c[0]), float(c[1]), float(c[2])};
    }
};

/// @brief Box-filters the supersampled @p canvas (@p super × @p super samples per pixel) into
/// a @p width × @p height opaque image.
io::Image downsample(const Canvas& canvas, int width, int height, int super)
{
    io::Image img(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            double acc[3] = {0, 0, 0};
            for (int sy = 0; sy < super; ++sy)
                for (int sx = 0; sx < super; ++sx) {
                    const auto& c = canvas.rgb[std::size_t(y * super + sy) * canvas.w + x * super + sx];
                    for (int q = 0; q < 3; ++q) acc[q] += c[q];
                }
            std::uint8_t* px = img.pixel(x, y);
            for (int q = 0; q < 3; ++q)
                px[q] = std::uint8_t(std::clamp(acc[q] / (super * super), 0.0, 1.0) * 255 + 0.5);
            px[3] = 255;
        }
    return img;
}

/// @brief Round dots with a dark rim (visible on any surface colour), depth-biased by @p bias
/// towards the viewer; @p project maps model space to canvas x, y, depth.
template <typename Project>
void drawDots(Canvas& canvas, const std::vector<RenderOptions::Dot>& dots, const Project& project, float bias,
              int super)
{
    for (const auto& dot : dots) {
        const auto c = project(dot.p);
        const int r = std::max(1, int(std::lround(dot.radiusPx * super)));
        for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx)
                if (dx * dx + dy * dy <= r * r) {
                    const bool rim = dx * dx + dy * dy > (r - super) * (r - super);
                    canvas.plot(int(c[0]) + dx, int(c[1]) + dy, float(c[2]) + bias,
                                rim ? std::array<double, 3>{0.1, 0.1, 0.1} : dot.rgb);
                }
    }
}

/// @brief Overlay segments with a square brush of their width, depth-biased by @p bias.
template <typename Project>
void drawSegments(Canvas& canvas, const std::vector<RenderOptions::Segment>& segments, const Project& project,
                  float bias, int super)
{
    for (const auto& sg : segments) {
        const Vec3 a = project(sg.a), b = project(sg.b);
        const int brush = std::max(super, int(std::lround(sg.widthPx * super))), half = brush / 2;
        const int steps = std::max(1, int(std::ceil(std::max(std::abs(b[0] - a[0]), std::abs(b[1] - a[1])))));
        for (int s = 0; s <= steps; ++s) {
            const double t = double(s) / steps;
            const int x = int(a[0] + t * (b[0] - a[0])), y = int(a[1] + t * (b[1] - a[1]));
            const float z = float(a[2] + t * (b[2] - a[2])) + bias;
            for (int dy = -half; dy < brush - half; ++dy)
                for (int dx = -half; dx < brush - half; ++dx) canvas.plot(x + dx, y + dy, z, sg.rgb);
        }
    }
}

/// @brief Draws every point of @p g as a depth-tested disc of radius 1.5 · @p super pixels,
/// shaded by |n·light| where the points have normals (0.85 otherwise); @p color(i) gives the
/// unshaded colour of point i.
template <typename Color>
void splatPoints(Canvas& canvas, const io::RawGeometry& g, const std::vector<Vec3>& screen, const Vec3& light,
                 int super, const Color& color)
{
    const int r = std::max(1, int(std::lround(super * 1.5)));
    for (std::size_t i = 0; i < g.positions.size(); ++i) {
        double shade = 0.85;
        if (g.hasNormals()) {
            const auto& nn = g.normals[i];
            shade = 0.3 + 0.7 * std::abs(dot(normalized(Vec3{nn[0], nn[1], nn[2]}), light));
        }
        std::array<double, 3> col = color(i);
        for (auto& q : col) q *= shade;
        const Vec3& s = screen[i];
        for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx)
                if (dx * dx + dy * dy <= r * r) canvas.plot(int(s[0]) + dx, int(s[1]) + dy, float(s[2]), col);
    }
}

/// @brief Fan-triangulates @p g's faces and fills them into @p canvas with two-sided Lambert
/// shading against @p light. @p screen holds the projected vertices; @p color(t, w0, w1, w2)
/// gives the unshaded colour at barycentric weights (w0, w1, w2) of triangle t[3].
template <typename Color>
void rasterizeFaces(Canvas& canvas, const io::RawGeometry& g, const std::vector<Vec3>& screen, const Vec3& light,
                    const Color& color)
{
    const int W = canvas.w, H = canvas.h;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t n = g.faceDegree(f);
        const std::uint32_t* c = g.faceBegin(f);
        for (std::uint32_t k = 1; k + 1 < n; ++k) {
            const std::uint32_t t[3] = {c[0], c[k], c[k + 1]};
            const Vec3 nrm = normalized(cross(sub(g.positions[t[1]], g.positions[t[0]]),
                                              sub(g.positions[t[2]], g.positions[t[0]])));
            const double shade = 0.25 + 0.75 * std::abs(dot(nrm, light));
            const Vec3 &a = screen[t[0]], &b = screen[t[1]], &d = screen[t[2]];
            const double area = (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]);
            if (std::abs(area) < 1e-12) continue;
            const int x0 = std::max(0, int(std::floor(std::min({a[0], b[0], d[0]}))));
            const int x1 = std::min(W - 1, int(std::ceil(std::max({a[0], b[0], d[0]}))));
            const int y0 = std::max(0, int(std::floor(std::min({a[1], b[1], d[1]}))));
            const int y1 = std::min(H - 1, int(std::ceil(std::max({a[1], b[1], d[1]}))));
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    const double px = x + 0.5, py = y + 0.5;
                    const double w1 = ((px - a[0]) * (d[1] - a[1]) - (py - a[1]) * (d[0] - a[0])) / area;
                    const double w2 = ((b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])) / area;
                    const double w0 = 1 - w1 - w2;
                    if (w0 < 0 || w1 < 0 || w2 < 0) continue;
                    const double z = w0 * a[2] + w1 * b[2] + w2 * d[2];
                    std::array<double, 3> col = color(t, w0, w1, w2);
                    for (auto& q : col) q *= shade;
                    canvas.plot(x, y, float(z), col);
                }
        }
    }
}

/// Edges used by exactly one face (boundary) or more than two (non-manifold), as vertex pairs.
void defectEdges(const io::RawGeometry& g, std::vector<std::array<std::uint32_t, 2>>& boundary,
                 std::vector<std::array<std::uint32_t, 2>>& nonmanifold)
{
    std::vector<std::uint64_t> keys;
    keys.reserve(g.faceIndices.size());
    for (std::size_t f = 0; f < g.fileFaces; ++f) {
        const std::uint32_t n = g.faceDegree(f);
        const std::uint32_t* c = g.faceBegin(f);
        for (std::uint32_t k = 0; k < n; ++k) {
            std::uint32_t a = c[k], b = c[(k + 1) % n];
            if (a == b) continue;
            if (a > b) std::swap(a, b);
            keys.push_back((std::uint64_t(a) << 32) | b);
        }
    }
    std::sort(keys.begin(), keys.end());
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        while (j < keys.size() && keys[j] == keys[i]) ++j;
        const std::array<std::uint32_t, 2> e{std::uint32_t(keys[i] >> 32), std::uint32_t(keys[i])};
        if (j - i == 1) boundary.push_back(e);
        else if (j - i > 2) nonmanifold.push_back(e);
        i = j;
    }
}

/// @brief The orthographic view every picture uses: looking at the centre of the box [lo, hi]
/// from the azimuth and elevation of the options, the box's bounding sphere filling 95% of the
/// shorter side of a W × H canvas. One frame, so pictures of the same model line up.
struct ViewFrame {
    Vec3 centre, toEye, right, up, light;
    double radius = 1, scale = 1;
    int W = 0, H = 0;
    ViewFrame(const Vec3& lo, const Vec3& hi, const RenderOptions& opts, int width, int height)
        : W(width), H(height)
    {
        centre = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
        radius = std::max(1e-30, 0.5 * std::sqrt(dot(sub(hi, lo), sub(hi, lo))));
        const double az = opts.azimuthDeg * M_PI / 180, el = opts.elevationDeg * M_PI / 180;
        // Frame (e1, e2, U) around the up axis: for U = +z it is (x, y, z), so the default view
        // is the one every picture has always used.
        Vec3 U = normalized(Vec3{opts.upAxis[0], opts.upAxis[1], opts.upAxis[2]});
        if (norm(U) == 0) U = {0, 0, 1};
        int a = 0;
        for (int k = 1; k < 3; ++k)
            if (std::abs(U[k]) > std::abs(U[a])) a = k;
        Vec3 e1{0, 0, 0};
        e1[(a + 1) % 3] = 1;
        e1 = normalized(sub(e1, geodesy::operator*(dot(e1, U), U)));
        const Vec3 e2 = cross(U, e1);
        const double ce = std::cos(el), se = std::sin(el), ca = std::cos(az), sa = std::sin(az);
        for (int k = 0; k < 3; ++k) toEye[k] = ce * (ca * e1[k] + sa * e2[k]) + se * U[k];
        right = cross(U, toEye);
        // Along the up axis the cross product vanishes; its limit is the azimuth's tangent.
        right = norm(right) > 1e-9 ? normalized(right) : normalized(Vec3{-sa * e1[0] + ca * e2[0],
                                                                          -sa * e1[1] + ca * e2[1],
                                                                          -sa * e1[2] + ca * e2[2]});
        up = cross(toEye, right);
        scale = 0.95 * std::min(W, H) / (2 * radius);
        light = normalized(Vec3{toEye[0] + 0.3 * up[0] - 0.2 * right[0], toEye[1] + 0.3 * up[1] - 0.2 * right[1],
                                toEye[2] + 0.3 * up[2] - 0.2 * right[2]});
    }
    /// Canvas x, y and depth towards the eye.
    Vec3 project(const Vec3& p) const
    {
        const Vec3 d = sub(p, centre);
        return Vec3{W / 2.0 + scale * dot(d, right), H / 2.0 - scale * dot(d, up), dot(d, toEye)};
    }
};

/// @brief The view of @p g's bounding box (renderToPng and renderDecalToPng share it).
ViewFrame viewOfPositions(const io::RawGeometry& g, const RenderOptions& opts, int W, int H)
{
    Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
            std::numeric_limits<double>::max()};
    Vec3 hi{-lo[0], -lo[1], -lo[2]};
    for (const auto& p : g.positions)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], p[a]);
            hi[a] = std::max(hi[a], p[a]);
        }
    if (g.positions.empty()) lo = hi = Vec3{0, 0, 0};
    return ViewFrame(lo, hi, opts, W, H);
}

} // namespace

void renderToPng(const std::string& path, const io::RawGeometry& g, const RenderOptions& opts)
{
    constexpr int kSuper = 2;
    const int W = opts.width * kSuper, H = opts.height * kSuper;
    Canvas canvas(W, H);

    // === View frame: orthographic, looking at the bounding-box centre.
    const ViewFrame view = viewOfPositions(g, opts, W, H);
    const Vec3& light = view.light;
    const double radius = view.radius;
    auto project = [&view](const Vec3& p) { return view.project(p); };
    std::vector<Vec3> screen(g.positions.size());
    for (std::size_t i = 0; i < g.positions.size(); ++i) screen[i] = project(g.positions[i]);

    double smin = std::numeric_limits<double>::max(), smax = -smin;
    const bool useScalar = opts.scalar.size() == g.positions.size() && !g.positions.empty();
    if (useScalar)
        for (double s : opts.scalar)
            if (std::isfinite(s)) {
                smin = std::min(smin, s);
                smax = std::max(smax, s);
            }
    auto vertexColor = [&](std::uint32_t v) -> std::array<double, 3> {
        if (!useScalar) return {0.78, 0.80, 0.84};
        const double s = opts.scalar[v];
        if (!std::isfinite(s)) return {0.55, 0.55, 0.55};
        return colorMap(smax > smin ? (s - smin) / (smax - smin) : 0.0);
    };

    // === Faces (fan-triangulated), two-sided Lambert shading.
    std::vector<std::array<double, 3>> colors(g.positions.size());
    for (std::size_t v = 0; v < colors.size(); ++v) colors[v] = vertexColor(std::uint32_t(v));
    // Isolines: the scalar interpolated per pixel, darkened within 6% of a step around each
    // multiple of the step (a band in value, so it widens where the field is flat).
    const bool isolines = useScalar && opts.isolines > 0 && smax > smin;
    const double step = isolines ? (smax - smin) / opts.isolines : 1.0;
    rasterizeFaces(canvas, g, screen, light, [&](const std::uint32_t* t, double w0, double w1, double w2) {
        const auto &ca = colors[t[0]], &cb = colors[t[1]], &cd = colors[t[2]];
        std::array<double, 3> col;
        for (int q = 0; q < 3; ++q) col[q] = w0 * ca[q] + w1 * cb[q] + w2 * cd[q];
        if (isolines) {
            const double s = w0 * opts.scalar[t[0]] + w1 * opts.scalar[t[1]] + w2 * opts.scalar[t[2]];
            if (std::isfinite(s)) {
                const double f = (s - smin) / step, frac = f - std::floor(f);
                if (std::min(frac, 1 - frac) < 0.06 && f > 0.5 && f < opts.isolines - 0.5)
                    for (auto& q : col) q *= 0.35;
            }
        }
        return col;
    });

    // === Points without faces: small depth-tested splats.
    if (g.faceCount() == 0)
        splatPoints(canvas, g, screen, light, kSuper, [&](std::size_t i) -> std::array<double, 3> {
            if (!useScalar && g.hasColors())
                return {g.colors[i][0] / 255.0, g.colors[i][1] / 255.0, g.colors[i][2] / 255.0};
            return vertexColor(std::uint32_t(i));
        });

    // === Defect edges drawn on top (slightly biased towards the viewer).
    if (opts.markDefects && g.fileFaces > 0) {
        std::vector<std::array<std::uint32_t, 2>> boundary, nonmanifold;
        defectEdges(g, boundary, nonmanifold);
        const float bias = float(0.01 * radius);
        auto drawEdges = [&](const std::vector<std::array<std::uint32_t, 2>>& edges,
                             const std::array<double, 3>& col) {
            for (const auto& e : edges) {
                const Vec3 &a = screen[e[0]], &b = screen[e[1]];
                const int steps = std::max(1, int(std::ceil(std::max(std::abs(b[0] - a[0]),
                                                                     std::abs(b[1] - a[1])))));
                for (int s = 0; s <= steps; ++s) {
                    const double t = double(s) / steps;
                    const double x = a[0] + t * (b[0] - a[0]), y = a[1] + t * (b[1] - a[1]);
                    const float z = float(a[2] + t * (b[2] - a[2])) + bias;
                    for (int dy = -kSuper; dy < kSuper; ++dy)
                        for (int dx = -kSuper; dx < kSuper; ++dx)
                            canvas.plot(int(x) + dx, int(y) + dy, z, col);
                }
            }
        };
        drawEdges(boundary, {0.85, 0.10, 0.10});
        drawEdges(nonmanifold, {0.10, 0.25, 0.90});
    }

    // === Overlay segments and dots (slightly biased towards the viewer, like defect edges).
    if (!opts.segments.empty() || !opts.dots.empty()) {
        const float bias = float(0.01 * radius);
        drawSegments(canvas, opts.segments, project, bias, kSuper);
        drawDots(canvas, opts.dots, project, 2 * bias, kSuper);
    }

    io::writePng(path, downsample(canvas, opts.width, opts.height, kSuper));
}

// === Cell pictures (voxel crusts)

namespace {

/// Cells as 8³ blocks of 512 bits (word x, bit y·8 + z, as OpenVDB leaves) for O(1) neighbour
/// tests while drawing; about 80 bytes per block instead of a hash entry per cell.
class CellBlocks {
public:
    explicit CellBlocks(const std::vector<voxel::CellCoord>& cells)
    {
        std::uint64_t lastKey = ~std::uint64_t(0);
        std::uint32_t last = 0;
        for (const auto& c : cells) {
            const std::uint64_t k = key(c);
            if (k != lastKey) {
                auto [it, added] = mIndex.try_emplace(k, std::uint32_t(mWords.size() / 8));
                if (added) mWords.resize(mWords.size() + 8, 0);
                lastKey = k;
                last = it->second;
            }
            mWords[std::size_t(last) * 8 + (c[0] & 7)] |= std::uint64_t(1) << ((c[1] & 7) * 8 + (c[2] & 7));
        }
    }
    bool contains(const voxel::CellCoord& c) const
    {
        const auto it = mIndex.find(key(c));
        if (it == mIndex.end()) return false;
        return mWords[std::size_t(it->second) * 8 + (c[0] & 7)] >> ((c[1] & 7) * 8 + (c[2] & 7)) & 1;
    }

private:
    static std::uint64_t key(const voxel::CellCoord& c)
    {
        auto part = [](std::int32_t v) { return std::uint64_t(std::uint32_t((v >> 3) + (1 << 20)) & 0x1FFFFFu); };
        return part(c[0]) << 42 | part(c[1]) << 21 | part(c[2]);
    }
    std::unordered_map<std::uint64_t, std::uint32_t> mIndex;
    std::vector<std::uint64_t> mWords;
};

} // namespace

CellPictureStats renderCellsToPng(const std::string& path, const CellPicture& pic, const RenderOptions& opts)
{
    constexpr int kSuper = 2;
    const int W = opts.width * kSuper, H = opts.height * kSuper;
    Canvas canvas(W, H);
    CellPictureStats stats;
    const double lambda = pic.grid.voxelSize;

    // === View frame as renderToPng, over the bounding box of the cells.
    voxel::CellCoord lo{0, 0, 0}, hi{0, 0, 0};
    if (!pic.cells.empty()) lo = hi = pic.cells[0];
    for (const auto& c : pic.cells)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], c[a]);
            hi[a] = std::max(hi[a], c[a] + 1);
        }
    const ViewFrame view(pic.grid.corner(lo), pic.grid.corner(hi), opts, W, H);
    const Vec3 &toEye = view.toEye, &light = view.light;
    const double scale = view.scale;
    auto project = [&view](const Vec3& p) { return view.project(p); };

    // === Per axis: the face towards the viewer (+a or -a) as a screen parallelogram
    // s0 + u·A + v·B (u, v in [0, 1]), identical for every cell up to translation.
    struct FaceShape {
        bool visible = false;
        int dir = 0;             // +1 or -1 along the axis
        Vec3 offset{}, A{}, B{}; // screen offset of the face origin from the cell corner, edges
        double inv[2][2]{};      // (u, v) from a screen offset
        int x0 = 0, x1 = 0, y0 = 0, y1 = 0; // pixel box relative to floor(s0)
        double shade = 1;
    };
    std::array<FaceShape, 3> shapes;
    const Vec3 origin = project(pic.grid.corner({0, 0, 0}));
    auto screenOf = [&](const Vec3& cellUnits) { // screen displacement of a vector in cells
        const Vec3 p = project(Vec3{pic.grid.origin[0] + lambda * cellUnits[0], pic.grid.origin[1] + lambda * cellUnits[1],
                                    pic.grid.origin[2] + lambda * cellUnits[2]});
        return sub(p, origin);
    };
    for (int a = 0; a < 3; ++a) {
        FaceShape& f = shapes[a];
        f.dir = toEye[a] >= 0 ? 1 : -1;
        Vec3 o{0, 0, 0}, ea{0, 0, 0}, eb{0, 0, 0};
        o[a] = f.dir > 0 ? 1 : 0;
        ea[(a + 1) % 3] = 1;
        eb[(a + 2) % 3] = 1;
        f.offset = screenOf(o);
        f.A = screenOf(ea);
        f.B = screenOf(eb);
        const double det = f.A[0] * f.B[1] - f.A[1] * f.B[0];
        f.visible = std::abs(det) > 1e-9 * (1 + scale * lambda * scale * lambda);
        if (!f.visible) continue; // edge-on
        f.inv[0][0] = f.B[1] / det;
        f.inv[0][1] = -f.B[0] / det;
        f.inv[1][0] = -f.A[1] / det;
        f.inv[1][1] = f.A[0] / det;
        const double xs[4] = {0, f.A[0], f.B[0], f.A[0] + f.B[0]}, ys[4] = {0, f.A[1], f.B[1], f.A[1] + f.B[1]};
        f.x0 = int(std::floor(*std::min_element(xs, xs + 4))) - 1;
        f.x1 = int(std::ceil(*std::max_element(xs, xs + 4))) + 1;
        f.y0 = int(std::floor(*std::min_element(ys, ys + 4))) - 1;
        f.y1 = int(std::ceil(*std::max_element(ys, ys + 4))) + 1;
        f.shade = 0.45 + 0.55 * std::abs(light[a]);
    }

    const CellBlocks blocks(pic.cells);
    const std::array<double, 3> solidRgb{0.78, 0.80, 0.84}, bridgeRgb{0.98, 0.55, 0.12};
    std::vector<std::uint8_t> xray(std::size_t(W) * H, 0); // a hidden bridge face lies behind
    const float bias = float(0.05 * lambda);
    // Draws one face; hidden bridge pixels go to the x-ray mask.
    auto drawFace = [&](const FaceShape& f, const Vec3& s0, const std::array<double, 3>& rgb, bool bridge) {
        const int bx = int(std::floor(s0[0])), by = int(std::floor(s0[1]));
        const int x0 = std::max(0, bx + f.x0), x1 = std::min(W - 1, bx + f.x1);
        const int y0 = std::max(0, by + f.y0), y1 = std::min(H - 1, by + f.y1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const double dx = x + 0.5 - s0[0], dy = y + 0.5 - s0[1];
                const double u = f.inv[0][0] * dx + f.inv[0][1] * dy, v = f.inv[1][0] * dx + f.inv[1][1] * dy;
                if (u < -1e-9 || v < -1e-9 || u > 1 + 1e-9 || v > 1 + 1e-9) continue;
                const float z = float(s0[2] + u * f.A[2] + v * f.B[2]);
                const std::size_t i = std::size_t(y) * W + x;
                if (z > canvas.depth[i]) {
                    canvas.depth[i] = z;
                    canvas.rgb[i] = {float(f.shade * rgb[0]), float(f.shade * rgb[1]), float(f.shade * rgb[2])};
                } else if (bridge && z + bias < canvas.depth[i]) {
                    xray[i] = 1;
                }
            }
    };

    // === Boundary faces towards the viewer, solid cells first, then bridge cells (so that a
    // bridge hidden by a solid cell drawn later is still caught by the x-ray test).
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t k = 0; k < pic.cells.size(); ++k) {
            const bool bridge = k < pic.bridge.size() && pic.bridge[k];
            if (bridge != (pass == 1)) continue;
            const auto& c = pic.cells[k];
            const Vec3 corner = screenOf(Vec3{double(c[0]), double(c[1]), double(c[2])});
            for (int a = 0; a < 3; ++a) {
                const FaceShape& f = shapes[a];
                if (!f.visible) continue;
                voxel::CellCoord nb = c;
                nb[a] += f.dir;
                if (blocks.contains(nb)) continue;
                const Vec3 s0{origin[0] + corner[0] + f.offset[0], origin[1] + corner[1] + f.offset[1],
                              origin[2] + corner[2] + f.offset[2]};
                drawFace(f, s0, bridge ? bridgeRgb : solidRgb, bridge);
                ++stats.faces;
                if (bridge) ++stats.bridgeFaces;
            }
        }
    // Bridge pixels on top stay; a solid pixel over a hidden bridge is tinted orange.
    for (std::size_t i = 0; i < xray.size(); ++i)
        if (xray[i])
            for (int q = 0; q < 3; ++q) canvas.rgb[i][q] = float(0.45 * canvas.rgb[i][q] + 0.55 * bridgeRgb[q]);

    const io::Image img = downsample(canvas, opts.width, opts.height, kSuper);
    for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
        const std::uint8_t* px = img.rgba.data() + i;
        if (px[0] > px[1] + 40 && px[1] > px[2] + 30) ++stats.bridgePixels;
    }
    io::writePng(path, img);
    return stats;
}

// === Decal pictures (appended for `decal`)

io::Image checkerboardImage(int squares, int side)
{
    squares = std::max(1, squares);
    side = std::max(squares, side);
    io::Image img(side, side);
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            const int a = x * squares / side, b = y * squares / side;
            std::uint32_t c = (a + b) % 2 ? 0x2a9d8fffu : 0xf4f4f4ffu;
            if (a == 0 && b == 0) c = 0xf4a261ffu;
            std::uint8_t* p = img.pixel(x, y);
            for (int q = 0; q < 4; ++q) p[q] = std::uint8_t(c >> (24 - 8 * q));
        }
    return img;
}

std::array<double, 4> sampleImageBilinear(const io::Image& image, double u, double v)
{
    if (image.width <= 0 || image.height <= 0) return {0, 0, 0, 0};
    // Texel centres at (i + 0.5) / W; v = 0 is the bottom row (row H − 1 of the image).
    const double x = std::clamp(u * image.width - 0.5, 0.0, double(image.width - 1));
    const double y = std::clamp((1.0 - v) * image.height - 0.5, 0.0, double(image.height - 1));
    const int x0 = int(x), y0 = int(y);
    const int x1 = std::min(x0 + 1, image.width - 1), y1 = std::min(y0 + 1, image.height - 1);
    const double fx = x - x0, fy = y - y0;
    std::array<double, 4> out{0, 0, 0, 0};
    auto add = [&](int px, int py, double w) {
        const std::uint8_t* t = image.rgba.data() + 4 * (std::size_t(py) * image.width + px);
        const double a = t[3] / 255.0;
        for (int q = 0; q < 3; ++q) out[q] += w * a * (t[q] / 255.0);
        out[3] += w * a;
    };
    add(x0, y0, (1 - fx) * (1 - fy));
    add(x1, y0, fx * (1 - fy));
    add(x0, y1, (1 - fx) * fy);
    add(x1, y1, fx * fy);
    return out;
}

void renderDecalToPng(const std::string& path, const io::RawGeometry& g, const std::vector<std::array<double, 2>>& uv,
                      const io::Image& image, const RenderOptions& opts, const std::array<double, 3>& base)
{
    if (uv.size() != g.vertexCount())
        throw std::invalid_argument("renderDecalToPng: " + std::to_string(uv.size()) + " (u, v) for " +
                                    std::to_string(g.vertexCount()) + " vertices");
    constexpr int kSuper = 2;
    const int W = opts.width * kSuper, H = opts.height * kSuper;
    Canvas canvas(W, H);

    // === View frame: as renderToPng(), so both pictures of one model line up.
    const ViewFrame view = viewOfPositions(g, opts, W, H);
    const Vec3& light = view.light;
    const double radius = view.radius;
    auto project = [&view](const Vec3& p) { return view.project(p); };
    std::vector<Vec3> screen(g.positions.size());
    for (std::size_t i = 0; i < g.positions.size(); ++i) screen[i] = project(g.positions[i]);
    auto decalColor = [&](double u, double v) -> std::array<double, 3> {
        if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1)) return base;
        const auto s = sampleImageBilinear(image, u, v);
        return {s[0] + (1 - s[3]) * base[0], s[1] + (1 - s[3]) * base[1], s[2] + (1 - s[3]) * base[2]};
    };

    // === Faces: (u, v) interpolated per pixel, the image sampled there.
    rasterizeFaces(canvas, g, screen, light, [&](const std::uint32_t* t, double w0, double w1, double w2) {
        const double u = w0 * uv[t[0]][0] + w1 * uv[t[1]][0] + w2 * uv[t[2]][0];
        const double v = w0 * uv[t[0]][1] + w1 * uv[t[1]][1] + w2 * uv[t[2]][1];
        return decalColor(u, v);
    });

    // === Points without faces: splats coloured at their own (u, v).
    if (g.faceCount() == 0)
        splatPoints(canvas, g, screen, light, kSuper, [&](std::size_t i) { return decalColor(uv[i][0], uv[i][1]); });

    // === Segments and dots (e.g. the decal centre), slightly biased towards the viewer.
    const float bias = float(0.02 * radius);
    drawSegments(canvas, opts.segments, project, 0.5f * bias, kSuper);
    drawDots(canvas, opts.dots, project, bias, kSuper);

    io::writePng(path, downsample(canvas, opts.width, opts.height, kSuper));
}

} // namespace quadcrust::tools
