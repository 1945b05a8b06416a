// SPDX-License-Identifier: MPL-2.0
/// @file geodesy_bench.cpp
/// @brief The anisotropic geodesics study of issue [A] (thesis 9.7, Figure 9.11, and the
/// refinement table of 9.6.1): error against a Lanthier reference versus runtime for STVD,
/// Dijkstra, Fast Marching (with and without triangle-inequality repair) and Lanthier, on shared
/// clean meshes, for vector-field and curvature metrics and γ ∈ {1, 10, 20, 50}.
///
/// Writes OUT/table.csv, OUT/refinement.csv and OUT/error_vs_runtime.png and prints markdown
/// tables. Not a test: build the target `quadcrust_geodesy_bench` and run it.
///   quadcrust_geodesy_bench [--out DIR] [--models a.off,b.obj,torus] [--metrics field,rot,curvature]
///                           [--ref-steiner S] [--no-ipopt] [--quick] [--replot DIR]
/// Metrics: `field` a smooth line field (a constant direction projected into each face, then
/// smoothed by 100 rounds of neighbour averaging; singular only where the topology forces it),
/// `projected` the same field unsmoothed (it turns erratically where the normal is nearly parallel
/// to the direction: shortcuts there that only fine Steiner graphs find), `rot` circles around the
/// z axis through the bounding-box centre (smooth on the synthetic torus), `curvature` the
/// curvature tensor norm. The Lanthier row with S/2 Steiner points (S = --ref-steiner) measures
/// how far the reference itself is from converged.
/// The model `torus` is a generated 96×48 torus (R 2, r 0.7).
#include "geodesy/dijkstra.h"
#include "geodesy/lanthier.h"
#include "geodesy/mesh_fast_marching.h"
#include "geodesy/stvd.h"
#include "geodesy/surface_norm.h"
#include "io/image.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "io/write.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

namespace {

using namespace quadcrust;
using namespace quadcrust::geodesy;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Mean |d − ref| / ref over vertices farther than 5% of the maximal reference distance
/// (relative errors right at the source say nothing about the method).
double meanRelError(const std::vector<double>& d, const std::vector<double>& ref)
{
    double maxRef = 0;
    for (double r : ref)
        if (std::isfinite(r)) maxRef = std::max(maxRef, r);
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
        if (!std::isfinite(ref[i]) || ref[i] <= 0.05 * maxRef) continue;
        sum += std::isfinite(d[i]) ? std::abs(d[i] - ref[i]) / ref[i] : 1.0;
        ++n;
    }
    return n ? sum / static_cast<double>(n) : 0.0;
}

/// 1-to-4 split (edge midpoints); original vertices keep their indices, so distances at them
/// compare across levels. Children keep the parent's index in @p parent.
io::RawGeometry subdivide(const io::RawGeometry& g, std::vector<std::uint32_t>& parent)
{
    io::RawGeometry out;
    out.positions = g.positions;
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
        const auto key = std::minmax(a, b);
        auto it = mid.find(key);
        if (it != mid.end()) return it->second;
        const auto id = static_cast<std::uint32_t>(out.positions.size());
        const auto& p = g.positions[a];
        const auto& q = g.positions[b];
        out.positions.push_back({0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])});
        mid.emplace(key, id);
        return id;
    };
    std::vector<std::uint32_t> newParent;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* c = g.faceBegin(f);
        const std::uint32_t a = c[0], b = c[1], d = c[2];
        const std::uint32_t ab = midpoint(a, b), bd = midpoint(b, d), da = midpoint(d, a);
        out.addTriangle(a, ab, da);
        out.addTriangle(ab, b, bd);
        out.addTriangle(da, bd, d);
        out.addTriangle(ab, bd, da);
        for (int i = 0; i < 4; ++i) newParent.push_back(parent.empty() ? std::uint32_t(f) : parent[f]);
    }
    parent = std::move(newParent);
    out.fileFaces = out.faceCount();
    return out;
}

std::vector<std::string> splitList(const std::string& s)
{
    std::vector<std::string> out;
    for (std::size_t p = 0; p != std::string::npos;) {
        const std::size_t q = s.find(',', p);
        out.push_back(s.substr(p, q == std::string::npos ? q : q - p));
        p = q == std::string::npos ? q : q + 1;
    }
    return out;
}

io::RawGeometry loadModel(const std::string& dataDir, const std::string& model)
{
    if (model == "torus") return io::makeTorus(2.0, 0.7, 96, 48);
    return io::read(dataDir + "/" + model);
}

/// Smooths a per-face line field: each iteration replaces a face's direction by the principal
/// eigenvector (within the face plane) of the sum of u·uᵀ over the face and its edge neighbours.
/// Outer products make the average sign-free, as a line field needs; the fixed point keeps only
/// the singularities the topology forces, like the smooth fields of the thesis' Figure 9.10.
std::vector<Vec3> smoothLineField(const SurfaceMesh& mesh, std::vector<Vec3> f, int iterations)
{
    std::vector<Vec3> next(f.size());
    for (int it = 0; it < iterations; ++it) {
        for (std::uint32_t i = 0; i < mesh.faceCount(); ++i) {
            double t[3][3] = {};
            auto add = [&](const Vec3& u) {
                for (int r = 0; r < 3; ++r)
                    for (int c = 0; c < 3; ++c) t[r][c] += u[r] * u[c];
            };
            add(f[i]);
            for (std::uint32_t e : mesh.faceEdges(i))
                for (std::uint32_t k = mesh.edgeFaceBegin(e); k < mesh.edgeFaceEnd(e); ++k)
                    if (mesh.edgeFace(k) != i) add(f[mesh.edgeFace(k)]);
            // 2×2 eigenproblem in the face frame (e1 = current direction, e2 = n × e1).
            const Vec3 n = mesh.faceNormal(i);
            const Vec3 e1 = f[i], e2 = cross(n, e1);
            auto quad = [&](const Vec3& a, const Vec3& b) {
                double q = 0;
                for (int r = 0; r < 3; ++r)
                    for (int c = 0; c < 3; ++c) q += a[r] * t[r][c] * b[c];
                return q;
            };
            const double a = quad(e1, e1), b = quad(e1, e2), d = quad(e2, e2);
            const double phi = 0.5 * std::atan2(2 * b, a - d);
            next[i] = normalized(std::cos(phi) * e1 + std::sin(phi) * e2);
        }
        f.swap(next);
    }
    return f;
}

/// Per-face field of the named kind (see the file comment).
std::vector<Vec3> benchField(const SurfaceMesh& mesh, const std::string& kind)
{
    if (kind == "projected") return projectedConstantField(mesh, normalized(Vec3{1, 0.3, 0.2}));
    if (kind != "rot") return smoothLineField(mesh, projectedConstantField(mesh, normalized(Vec3{1, 0.3, 0.2})), 100);
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& p : mesh.positions())
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], p[c]);
            hi[c] = std::max(hi[c], p[c]);
        }
    const Vec3 centre = 0.5 * (lo + hi);
    std::vector<Vec3> f(mesh.faceCount());
    for (std::uint32_t i = 0; i < mesh.faceCount(); ++i) {
        const auto& t = mesh.triangle(i);
        const Vec3 c = (1.0 / 3) * (mesh.position(t[0]) + mesh.position(t[1]) + mesh.position(t[2]));
        f[i] = cross(Vec3{0, 0, 1}, c - centre);
    }
    return f;
}

struct Row {
    std::string model, metric, method;
    double gamma = 0;
    int param = 0; ///< k, Steiner points, or FMM repair mode (0 none, 1 ipopt, 2 iterative)
    double error = 0, seconds = 0, preprocess = 0;
};

/// Log-log scatter plot, one panel per γ (no text: the markdown legend names the colours).
/// 5×7 glyphs for the plot's labels (rows top to bottom, bit 4 = left column). libpng draws no
/// text and the bench links nothing else, so the few characters needed are spelled out here.
const std::map<char, std::array<std::uint8_t, 7>>& glyphs()
{
    static const std::map<char, std::array<std::uint8_t, 7>> g = {
        {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},
        {'2', {14, 17, 1, 2, 4, 8, 31}},     {'3', {31, 2, 4, 2, 1, 17, 14}},
        {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
        {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},
        {'8', {14, 17, 17, 14, 17, 17, 14}}, {'9', {14, 17, 17, 15, 1, 2, 12}},
        {'-', {0, 0, 0, 31, 0, 0, 0}},       {'.', {0, 0, 0, 0, 0, 12, 12}},
        {'%', {24, 25, 2, 4, 8, 19, 3}},     {'=', {0, 0, 31, 0, 31, 0, 0}},
        {'+', {0, 4, 4, 31, 4, 4, 0}},       {'(', {2, 4, 8, 8, 8, 4, 2}},
        {')', {8, 4, 2, 2, 2, 4, 8}},        {' ', {0, 0, 0, 0, 0, 0, 0}},
        {'A', {14, 17, 17, 31, 17, 17, 17}}, {'C', {14, 17, 16, 16, 16, 17, 14}},
        {'D', {30, 17, 17, 17, 17, 17, 30}}, {'E', {31, 16, 16, 30, 16, 16, 31}},
        {'F', {31, 16, 16, 30, 16, 16, 16}}, {'G', {14, 17, 16, 23, 17, 17, 15}},
        {'H', {17, 17, 17, 31, 17, 17, 17}}, {'I', {14, 4, 4, 4, 4, 4, 14}},
        {'J', {7, 2, 2, 2, 2, 18, 12}},      {'K', {17, 18, 20, 24, 20, 18, 17}},
        {'L', {16, 16, 16, 16, 16, 16, 31}}, {'M', {17, 27, 21, 21, 17, 17, 17}},
        {'N', {17, 17, 25, 21, 19, 17, 17}}, {'O', {14, 17, 17, 17, 17, 17, 14}},
        {'P', {30, 17, 17, 30, 16, 16, 16}}, {'R', {30, 17, 17, 30, 20, 18, 17}},
        {'S', {15, 16, 16, 14, 1, 1, 30}},   {'T', {31, 4, 4, 4, 4, 4, 4}},
        {'U', {17, 17, 17, 17, 17, 17, 14}}, {'V', {17, 17, 17, 17, 17, 10, 4}},
        {'W', {17, 17, 17, 21, 21, 21, 10}}, {'Z', {31, 1, 2, 4, 8, 16, 31}},
        {',', {0, 0, 0, 0, 12, 4, 8}},
    };
    return g;
}

void plot(const std::string& path, const std::vector<Row>& rows, const std::vector<double>& gammas)
{
    const int panel = 360, left = 52, gap = 60, top = 34, bottom = 64;
    const int width = left + static_cast<int>(gammas.size()) * (panel + gap) - gap + 16;
    io::Image img(width, top + panel + bottom, 0xffffffffu);
    auto put = [&](int x, int y, std::uint32_t rgb) {
        if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
        std::uint8_t* p = img.pixel(x, y);
        p[0] = rgb >> 16 & 255;
        p[1] = rgb >> 8 & 255;
        p[2] = rgb & 255;
        p[3] = 255;
    };
    // Text of 6-pixel advance (×scale); align 0 left, 1 centred, 2 right of x.
    auto text = [&](int x, int y, const std::string& str, int align, int scale = 1, std::uint32_t rgb = 0x000000) {
        const int w = static_cast<int>(str.size()) * 6 * scale;
        x -= align == 1 ? w / 2 : align == 2 ? w : 0;
        for (char ch : str) {
            const auto it = glyphs().find(ch);
            if (it != glyphs().end())
                for (int r = 0; r < 7; ++r)
                    for (int c = 0; c < 5; ++c)
                        if (it->second[r] >> (4 - c) & 1)
                            for (int sy = 0; sy < scale; ++sy)
                                for (int sx = 0; sx < scale; ++sx) put(x + c * scale + sx, y + r * scale + sy, rgb);
            x += 6 * scale;
        }
    };
    auto square = [&](int cx, int cy, int rad, std::uint32_t rgb) {
        for (int dy = -rad; dy <= rad; ++dy)
            for (int dx = -rad; dx <= rad; ++dx) put(cx + dx, cy + dy, rgb);
    };
    const double lx0 = -4, lx1 = 2, ly0 = -4, ly1 = 0.5; // 0.1 ms..100 s, 0.01%..316%
    const char* timeTicks[] = {"1E-4", "1E-3", "0.01", "0.1", "1", "10", "100"};
    const char* errorTicks[] = {"0.01%", "0.1%", "1%", "10%", "100%"};
    for (std::size_t gi = 0; gi < gammas.size(); ++gi) {
        const int ox = left + static_cast<int>(gi) * (panel + gap), oy = top;
        char title[32];
        std::snprintf(title, sizeof title, "GAMMA = %g", gammas[gi]);
        text(ox + panel / 2, 8, title, 1, 2);
        for (int d = 0; d <= 6; ++d) { // vertical decade lines (time)
            for (int y = 0; y < panel; ++y) put(ox + d * panel / 6, oy + y, d == 0 ? 0x000000 : 0xdddddd);
            text(ox + d * panel / 6, oy + panel + 5, timeTicks[d], 1);
        }
        for (int d = 0; d <= 4; ++d) { // horizontal decade lines (error)
            const int y = oy + panel - static_cast<int>(d / (ly1 - ly0) * panel);
            for (int x = 0; x < panel; ++x) put(ox + x, y, d == 0 ? 0x000000 : 0xdddddd);
            text(ox - 4, y - 3, errorTicks[d], 2);
        }
        text(ox + panel / 2, oy + panel + 17, "SECONDS", 1);
        for (const Row& r : rows) {
            if (r.gamma != gammas[gi] || !(r.error > 0) || !(r.seconds > 0)) continue;
            const double t = std::log10(r.seconds + r.preprocess), e = std::log10(r.error);
            const int px = ox + static_cast<int>((t - lx0) / (lx1 - lx0) * panel);
            const int py = oy + panel - static_cast<int>((std::clamp(e, ly0, ly1) - ly0) / (ly1 - ly0) * panel);
            std::uint32_t c = 0x000000;
            if (r.method == "stvd") c = r.param == 1 ? 0x000000 : 0x1f4fd0; // Dijkstra = k 1: black
            else if (r.method == "fmm") c = r.param == 0 ? 0xf08000 : 0xd01010;
            else if (r.method == "lanthier") c = 0x10a030;
            square(px, py, r.method == "stvd" ? 2 + r.param / 4 : 3, c);
        }
    }
    // === Legend and the error axis' name.
    text(4, top + panel + 36, "MEAN REL. ERROR (VERTICAL, LOG) OVER SECONDS PER MODEL (LOG):", 0);
    const std::pair<const char*, std::uint32_t> legend[] = {{"STVD (SIZE GROWS WITH K)", 0x1f4fd0},
                                                            {"DIJKSTRA", 0x000000},
                                                            {"LANTHIER", 0x10a030},
                                                            {"FMM", 0xf08000},
                                                            {"FMM + REPAIR", 0xd01010}};
    int lx = 4;
    for (const auto& [name, rgb] : legend) {
        square(lx + 4, top + panel + 53, 3, rgb);
        text(lx + 12, top + panel + 50, name, 0);
        lx += 12 + 6 * static_cast<int>(std::strlen(name)) + 24;
    }
    io::writePng(path, img);
}

/// Rows of a table.csv this bench wrote (for --replot).
std::vector<Row> readTable(const std::string& file)
{
    std::vector<Row> rows;
    std::FILE* f = std::fopen(file.c_str(), "r");
    if (!f) {
        std::fprintf(stderr, "cannot read %s\n", file.c_str());
        std::exit(1);
    }
    char line[1024];
    for (bool header = true; std::fgets(line, sizeof line, f); header = false) {
        if (header) continue;
        std::vector<std::string> c = splitList(std::string(line, std::strcspn(line, "\r\n")));
        if (c.size() != 8) continue;
        rows.push_back({c[0], c[1], c[3], std::atof(c[2].c_str()), std::atoi(c[4].c_str()), std::atof(c[5].c_str()),
                        std::atof(c[6].c_str()), std::atof(c[7].c_str())});
    }
    std::fclose(f);
    return rows;
}

} // namespace

int main(int argc, char** argv)
{
    std::string outDir = "geodesy-bench";
    std::string dataDir = QUADCRUST_SHARED_DATA;
    std::vector<std::string> models = {"clean/block.off", "clean/spot.obj", "clean/fertility.off"};
    std::vector<std::string> metrics = {"field", "curvature"};
    int refSteiner = 50;
    bool quick = false, ipopt = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "missing value for %s\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--out") outDir = next();
        else if (a == "--data") dataDir = next();
        else if (a == "--ref-steiner") refSteiner = std::atoi(next().c_str());
        else if (a == "--quick") quick = true;
        else if (a == "--no-ipopt") ipopt = false;
        else if (a == "--replot") { // redraw DIR/error_vs_runtime.png from DIR/table.csv
            const std::string dir = next();
            plot(dir + "/error_vs_runtime.png", readTable(dir + "/table.csv"), {1, 10, 20, 50});
            return 0;
        }
        else if (a == "--models") models = splitList(next());
        else if (a == "--metrics") metrics = splitList(next());
        else {
            std::fprintf(stderr, "usage: %s [--out DIR] [--data DIR] [--models a,b] [--metrics m,n] "
                                 "[--ref-steiner S] [--no-ipopt] [--quick] [--replot DIR]\n", argv[0]);
            return 2;
        }
    }
    std::filesystem::create_directories(outDir);
    const std::vector<double> gammas = quick ? std::vector<double>{1, 20} : std::vector<double>{1, 10, 20, 50};
    const std::vector<int> ks = quick ? std::vector<int>{1, 4, 8} : std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
    std::vector<int> steiners = quick ? std::vector<int>{2, 5} : std::vector<int>{2, 5, 10, 20};
    if (refSteiner / 2 > steiners.back()) steiners.push_back(refSteiner / 2);

    // === Reference validation on a plane, where exact distances are known
    {
        io::RawGeometry g;
        const int n = 16;
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) {
                const double jx = (i > 0 && i < n) ? 0.2 * std::sin(7.0 * i + 3.0 * j) / n : 0;
                const double jy = (j > 0 && j < n) ? 0.2 * std::cos(5.0 * i + 11.0 * j) / n : 0;
                g.positions.push_back({double(i) / n + jx, double(j) / n + jy, 0});
            }
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
                g.addTriangle(a, b, c);
                g.addTriangle(a, c, d);
            }
        // The plane is convex, so under a constant metric the distance is the metric length of
        // the straight segment: exact at γ = 1 and, along a constant field, at γ = 20 too.
        SurfaceMesh mesh(g);
        const std::uint32_t src = (n / 2) * (n + 1) + n / 3;
        const Vec3 u = normalized(Vec3{1, 0.3, 0}), w{-u[1], u[0], 0};
        for (double gamma : {1.0, 20.0}) {
            const TensorNorm norm = directionFieldNorm(mesh, projectedConstantField(mesh, u), gamma);
            std::vector<double> exact(mesh.vertexCount());
            for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
                const Vec3 d = mesh.position(v) - mesh.position(src);
                exact[v] = std::hypot(dot(d, u), gamma * dot(d, w));
            }
            LanthierOptions lo;
            lo.steiner = refSteiner;
            const auto t0 = Clock::now();
            const auto ref = lanthierDistance(norm, {src}, lo);
            std::printf("reference check (plane, constant metric, gamma %g, Lanthier s=%d): mean rel. error "
                        "%.4f%% vs exact, %.2f s\n", gamma, refSteiner, 100 * meanRelError(ref.distance, exact),
                        secondsSince(t0));
        }
        std::printf("\n");
    }

    // === Error over runtime on the shared meshes
    std::vector<Row> rows;
    for (const std::string& model : models) {
        const io::RawGeometry g = loadModel(dataDir, model);
        SurfaceMesh mesh(g);
        const std::uint32_t src = 0;
        for (const std::string& metric : metrics) {
            for (double gamma : gammas) {
                std::unique_ptr<TensorNorm> norm;
                if (metric != "curvature")
                    norm = std::make_unique<TensorNorm>(directionFieldNorm(mesh, benchField(mesh, metric), gamma));
                else norm = std::make_unique<TensorNorm>(curvatureNorm(mesh, gamma));
                LanthierOptions lo;
                lo.steiner = refSteiner;
                auto t0 = Clock::now();
                const auto ref = lanthierDistance(*norm, {src}, lo).distance;
                const double refSeconds = secondsSince(t0);
                std::fprintf(stderr, "%s %s gamma %g: reference %.1f s\n", model.c_str(), metric.c_str(),
                             gamma, refSeconds);
                StvdSolver stvd(*norm);
                for (int k : ks) {
                    StvdOptions so;
                    so.k = k;
                    t0 = Clock::now();
                    const auto r = stvd.distance({src}, so);
                    rows.push_back({model, metric, "stvd", gamma, k, meanRelError(r.distance, ref), secondsSince(t0), 0});
                }
                for (int s : steiners) {
                    LanthierOptions l;
                    l.steiner = s;
                    t0 = Clock::now();
                    const auto r = lanthierDistance(*norm, {src}, l);
                    rows.push_back({model, metric, "lanthier", gamma, s, meanRelError(r.distance, ref), secondsSince(t0), 0});
                }
                for (int repair : {0, 1, 2}) {
                    if (repair == 1 && !ipopt) continue;
                    t0 = Clock::now();
                    std::vector<double> len = discreteEdgeLengths(*norm);
                    if (repair) {
                        TriangleRepairOptions ro;
                        ro.method = repair == 1 ? TriangleRepairMethod::LeastSquares : TriangleRepairMethod::Iterative;
                        len = repairTriangleInequality(mesh, len, ro).lengths;
                    }
                    const double pre = secondsSince(t0);
                    t0 = Clock::now();
                    const auto r = meshFastMarching(mesh, len, {src});
                    rows.push_back({model, metric, "fmm", gamma, repair, meanRelError(r.distance, ref), secondsSince(t0), pre});
                }
            }
        }
    }

    std::FILE* csv = std::fopen((outDir + "/table.csv").c_str(), "w");
    if (!csv) {
        std::fprintf(stderr, "cannot write %s/table.csv\n", outDir.c_str());
        return 1;
    }
    std::fprintf(csv, "model,metric,gamma,method,param,mean_rel_error,seconds,preprocess_seconds\n");
    for (const Row& r : rows)
        std::fprintf(csv, "%s,%s,%g,%s,%d,%.6g,%.6g,%.6g\n", r.model.c_str(), r.metric.c_str(), r.gamma,
                     r.method.c_str(), r.param, r.error, r.seconds, r.preprocess);
    std::fclose(csv);

    // Summed over models and metrics, as Figure 9.11 does.
    std::printf("| gamma | method | param | mean rel. error (avg over cases) | summed seconds |\n|---|---|---|---|---|\n");
    std::map<std::tuple<double, std::string, int>, std::pair<double, double>> agg;
    std::map<std::tuple<double, std::string, int>, int> cnt;
    for (const Row& r : rows) {
        auto& a = agg[{r.gamma, r.method, r.param}];
        a.first += r.error;
        a.second += r.seconds + r.preprocess;
        ++cnt[{r.gamma, r.method, r.param}];
    }
    for (const auto& [key, v] : agg) {
        const auto& [gamma, method, param] = key;
        std::printf("| %g | %s | %d | %.2f%% | %.3f |\n", gamma, method.c_str(), param,
                    100 * v.first / cnt[key], v.second);
    }
    plot(outDir + "/error_vs_runtime.png", rows, gammas);
    std::printf("\nplot: %s/error_vs_runtime.png (panels gamma %s; x log10 seconds -4..2, y log10 "
                "error -4..0.5, decade lines; blue STVD (size grows with k), black Dijkstra, green Lanthier, "
                "orange FMM without repair, red FMM with repair)\n",
                outDir.c_str(), quick ? "1, 20" : "1, 10, 20, 50");

    // === Refinement (9.6.1): 1-to-4 splits with k grown by √2 per level, γ = 20, field metric
    std::FILE* ref = std::fopen((outDir + "/refinement.csv").c_str(), "w");
    if (!ref) {
        std::fprintf(stderr, "cannot write %s/refinement.csv\n", outDir.c_str());
        return 1;
    }
    std::fprintf(ref, "model,level,k,faces,mean_rel_error,seconds\n");
    const std::string refineField = metrics.front() == "curvature" ? "field" : metrics.front();
    std::printf("\nrefinement, gamma 20, %s field\n", refineField.c_str());
    std::printf("\n| model | level | k | faces | STVD mean rel. error | seconds |\n|---|---|---|---|---|---|\n");
    const int levels = quick ? 2 : 4;
    for (const std::string& model : models) {
        io::RawGeometry g = loadModel(dataDir, model);
        SurfaceMesh coarse(g);
        const auto field0 = benchField(coarse, refineField);
        const TensorNorm norm0 = directionFieldNorm(coarse, field0, 20.0);
        LanthierOptions lo;
        lo.steiner = refSteiner;
        const auto refD = lanthierDistance(norm0, {0}, lo).distance;
        std::vector<std::uint32_t> parent;
        const int kLevel[] = {7, 10, 14, 20};
        for (int level = 0; level < levels; ++level) {
            if (level > 0) g = subdivide(g, parent);
            SurfaceMesh mesh(g);
            std::vector<Vec3> field(mesh.faceCount());
            for (std::uint32_t f = 0; f < mesh.faceCount(); ++f) field[f] = field0[parent.empty() ? f : parent[f]];
            const TensorNorm norm = directionFieldNorm(mesh, field, 20.0);
            StvdOptions so;
            so.k = kLevel[level];
            const auto t0 = Clock::now();
            auto r = stvdDistance(norm, {0}, so).distance;
            const double sec = secondsSince(t0);
            r.resize(coarse.vertexCount()); // original vertices keep their indices
            const double err = meanRelError(r, refD);
            std::fprintf(ref, "%s,%d,%d,%zu,%.6g,%.6g\n", model.c_str(), level, so.k, mesh.faceCount(), err, sec);
            std::printf("| %s | %d | %d | %zu | %.2f%% | %.3f |\n", model.c_str(), level, so.k,
                        mesh.faceCount(), 100 * err, sec);
        }
    }
    std::fclose(ref);
    return 0;
}
