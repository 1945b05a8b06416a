// SPDX-License-Identifier: MPL-2.0
/// @file layout_bench.cpp
/// @brief The layout pipeline on broken inputs (issue [P], thesis ch. 4–6 on the point domain
/// and the crust of ch. 10): every shared clean model as it is and as variants made here — its
/// vertices as a point cloud (without and with normals), the point cloud with Gaussian noise,
/// a shuffled soup (STL, which the reader welds back, and OBJ, which stays unwelded), the mesh
/// with small and with large holes, and the mesh cut open along a crack — each run through the
/// `quadcrust` binary as a child process (`--threads 2 layout IN -o L.obj --quads Q.obj --json
/// --quiet`). Per run: domain, valid, patches, E_angle_deg, wall seconds, CPU seconds and peak
/// RSS (wait4), beside the clean mesh's run of the same invocation as the ratios
/// time/time_clean and peak/peak_clean (goal: ≤ 2× the clean mesh's time). A run that fails is
/// a row with its exit code and error line.
///
/// Writes OUT/inputs/ (the variants), OUT/runs/ (layouts, quad meshes, captured output),
/// OUT/layout_bench.csv, OUT/layout_bench.json and OUT/layout_bench.md; prints the markdown
/// table. Not a test: `make bench-layout`, or build the target `quadcrust_layout_bench` and run
///   quadcrust_layout_bench [--out DIR] [--models eight.off,block.off,...] [--variants clean,points,...]
///                          [--cli PATH] [--data DIR] [--threads N] [--timeout S] [--repeat N]
///                          [--seed S] [--noise F] [--holes K] [--hole-radius F]
///                          [--large-hole-radius F] [--crack-length F] [--layout-args "ARGS"]
/// Models are names in DATA/clean/, paths relative to DATA, or paths. Lengths are fractions of
/// the model's bounding-box diagonal.
#include "io/read.h"
#include "io/write.h"
#include "tests/layout/shapes.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <malloc.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using namespace quadcrust;
using Vec3d = std::array<double, 3>;
using Clock = std::chrono::steady_clock;

/// Everything the command line sets.
struct BenchOptions {
    std::string outDir = "bench-out/layout";
    std::string dataDir = QUADCRUST_SHARED_DATA;
    std::string cli = QUADCRUST_CLI;
    std::vector<std::string> models = {"eight.off", "bob_small.ply", "block.off", "3holes.off", "fertility.off"};
    std::vector<std::string> variants = {"clean", "points",   "points_normals", "noisy",      "soup",
                                         "soup_obj", "holed", "holed_large",    "cracked"};
    int threads = 2;
    double timeout = 1800;       ///< seconds per run; the child is killed after it
    int repeat = 1;              ///< runs per input; the fastest is reported
    std::uint64_t seed = 1;      ///< noise, shuffle, hole centres and crack ends
    double noise = 0.002;        ///< Gaussian σ, fraction of the diagonal
    int holes = 3;               ///< hole centres (input vertices)
    double holeRadius = 0.02;    ///< faces with a vertex closer than this to a centre go
    double largeHoleRadius = 0.05; ///< the same for `holed_large`
    double crackLength = 0.25;   ///< crack along an edge path about this long
    std::vector<std::string> layoutArgs;
};

// === Small geometry helpers

Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double length(const Vec3d& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
Vec3d cross(const Vec3d& a, const Vec3d& b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double bboxDiagonal(const io::RawGeometry& g)
{
    Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3d& p : g.positions)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], p[k]);
            hi[k] = std::max(hi[k], p[k]);
        }
    return g.positions.empty() ? 0.0 : length(sub(hi, lo));
}

/// Uniform in (0, 1] from the raw 64-bit output (the same with every standard library, unlike
/// std::uniform_real_distribution / std::normal_distribution).
double uniform01(std::mt19937_64& rng) { return (double(rng() >> 11) + 1.0) * 0x1p-53; }

/// Standard normal by Box–Muller.
double gaussian(std::mt19937_64& rng)
{
    const double u1 = uniform01(rng), u2 = uniform01(rng);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

/// @p g's vertices, each moved by a Gaussian of standard deviation @p sigma per coordinate.
io::RawGeometry noisyPointsOf(const io::RawGeometry& g, double sigma, std::uint64_t seed)
{
    io::RawGeometry p = test::vertexPoints(g, false);
    std::mt19937_64 rng(seed);
    for (Vec3d& x : p.positions)
        for (double& c : x) c += sigma * gaussian(rng);
    return p;
}

/// @p count distinct vertex indices of @p g drawn with @p rng.
std::vector<std::uint32_t> seededVertices(const io::RawGeometry& g, int count, std::mt19937_64& rng)
{
    std::vector<std::uint32_t> picks;
    while (int(picks.size()) < std::min<int>(count, int(g.vertexCount()))) {
        const std::uint32_t v = std::uint32_t(rng() % g.vertexCount());
        if (std::find(picks.begin(), picks.end(), v) == picks.end()) picks.push_back(v);
    }
    return picks;
}

/// Removes the faces with a corner closer than @p radius to one of @p holes seeded vertices,
/// and the vertices only they used (test::keepFaces). @p removed counts the faces.
io::RawGeometry holedOf(const io::RawGeometry& g, int holes, double radius, std::uint64_t seed,
                        std::size_t& removed)
{
    std::mt19937_64 rng(seed);
    std::vector<Vec3d> centres;
    for (std::uint32_t v : seededVertices(g, holes, rng)) centres.push_back(g.positions[v]);
    io::RawGeometry h = test::keepFaces(g, [&](std::size_t f) {
        for (std::uint32_t k = 0; k < g.faceDegree(f); ++k)
            for (const Vec3d& c : centres)
                if (length(sub(g.positions[g.faceBegin(f)[k]], c)) < radius) return false;
        return true;
    });
    removed = g.faceCount() - h.faceCount();
    return h;
}

/// Cuts @p g open along a curve: the shortest edge path (Dijkstra) from a seeded vertex to the
/// vertex whose path distance is nearest @p targetLength. Every vertex on the path whose faces
/// the cut edges separate into several fans (the interior path vertices) gets one copy per fan
/// after the first; the two end vertices stay shared, so the crack is a slit of zero width
/// with one boundary loop. @p pathEdges and @p duplicated report what was done.
io::RawGeometry crackedOf(const io::RawGeometry& g, double targetLength, std::uint64_t seed, std::size_t& pathEdges,
                          std::size_t& duplicated)
{
    const std::size_t nv = g.vertexCount();
    // === Edge graph and vertex → faces
    std::vector<std::vector<std::pair<std::uint32_t, double>>> adj(nv);
    std::vector<std::vector<std::uint32_t>> vertexFaces(nv);
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* c = g.faceBegin(f);
        const std::uint32_t d = g.faceDegree(f);
        for (std::uint32_t k = 0; k < d; ++k) {
            const std::uint32_t a = c[k], b = c[(k + 1) % d];
            const double l = length(sub(g.positions[a], g.positions[b]));
            adj[a].push_back({b, l});
            adj[b].push_back({a, l});
            vertexFaces[a].push_back(std::uint32_t(f));
        }
    }
    // === Dijkstra from the seeded start
    std::mt19937_64 rng(seed);
    const std::uint32_t start = seededVertices(g, 1, rng)[0];
    std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
    std::vector<std::uint32_t> pred(nv, UINT32_MAX);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    dist[start] = 0;
    heap.push({0, start});
    while (!heap.empty()) {
        const auto [d, v] = heap.top();
        heap.pop();
        if (d > dist[v]) continue;
        for (const auto& [w, l] : adj[v])
            if (d + l < dist[w]) {
                dist[w] = d + l;
                pred[w] = v;
                heap.push({dist[w], w});
            }
    }
    std::uint32_t end = start;
    for (std::uint32_t v = 0; v < nv; ++v)
        if (std::isfinite(dist[v]) && std::abs(dist[v] - targetLength) < std::abs(dist[end] - targetLength)) end = v;
    std::vector<std::uint32_t> path;
    for (std::uint32_t v = end; v != UINT32_MAX; v = pred[v]) path.push_back(v);
    pathEdges = path.size() - 1;
    std::map<std::pair<std::uint32_t, std::uint32_t>, bool> cut;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) cut[std::minmax(path[i], path[i + 1])] = true;

    // === Split the fans around every path vertex at the cut edges
    io::RawGeometry out;
    out.positions = g.positions;
    out.faceOffsets = g.faceOffsets;
    out.faceIndices = g.faceIndices;
    duplicated = 0;
    for (std::uint32_t v : path) {
        const std::vector<std::uint32_t>& faces = vertexFaces[v];
        // Union-find over v's faces: two faces join when they share an uncut edge (v, w).
        std::vector<std::size_t> parent(faces.size());
        std::iota(parent.begin(), parent.end(), 0);
        std::function<std::size_t(std::size_t)> root = [&](std::size_t i) {
            return parent[i] == i ? i : parent[i] = root(parent[i]);
        };
        std::map<std::uint32_t, std::vector<std::size_t>> byNeighbour; // w → faces with edge (v, w)
        for (std::size_t i = 0; i < faces.size(); ++i) {
            const std::uint32_t* c = g.faceBegin(faces[i]);
            const std::uint32_t d = g.faceDegree(faces[i]);
            for (std::uint32_t k = 0; k < d; ++k)
                if (c[k] == v) {
                    byNeighbour[c[(k + 1) % d]].push_back(i);
                    byNeighbour[c[(k + d - 1) % d]].push_back(i);
                }
        }
        for (const auto& [w, fs] : byNeighbour)
            if (!cut.count(std::minmax(v, w)))
                for (std::size_t i = 1; i < fs.size(); ++i) parent[root(fs[i])] = root(fs[0]);
        std::map<std::size_t, std::uint32_t> copyOf; // fan root → vertex index
        for (std::size_t i = 0; i < faces.size(); ++i) {
            const std::size_t r = root(i);
            if (copyOf.empty()) copyOf[r] = v;
            auto it = copyOf.find(r);
            if (it == copyOf.end()) {
                it = copyOf.emplace(r, std::uint32_t(out.positions.size())).first;
                out.positions.push_back(g.positions[v]);
                ++duplicated;
            }
            for (std::uint32_t k = out.faceOffsets[faces[i]]; k < out.faceOffsets[faces[i] + 1]; ++k)
                if (g.faceIndices[k] == v) out.faceIndices[k] = it->second;
        }
    }
    out.fileFaces = out.faceCount();
    return out;
}

// === Writers the io library does not have (XYZ points, binary STL)

void writeXyz(const std::string& path, const io::RawGeometry& g)
{
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    for (std::size_t i = 0; i < g.vertexCount(); ++i) {
        const Vec3d& p = g.positions[i];
        if (g.hasNormals())
            std::fprintf(f, "%.17g %.17g %.17g %.9g %.9g %.9g\n", p[0], p[1], p[2], g.normals[i][0], g.normals[i][1],
                         g.normals[i][2]);
        else std::fprintf(f, "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    }
    if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
}

/// Binary STL; polygons fan-split. Positions become float (equal doubles stay equal, so the
/// reader's welding by exact position sees the same corners the soup had).
void writeStl(const std::string& path, const io::RawGeometry& g)
{
    std::vector<std::array<std::uint32_t, 3>> tris;
    for (std::size_t f = 0; f < g.faceCount(); ++f)
        for (std::uint32_t k = 1; k + 1 < g.faceDegree(f); ++k)
            tris.push_back({g.faceBegin(f)[0], g.faceBegin(f)[k], g.faceBegin(f)[k + 1]});
    std::string bytes(80, '\0');
    std::memcpy(bytes.data(), "quadcrust_layout_bench soup", 27);
    auto put = [&](const void* p, std::size_t n) { bytes.append(static_cast<const char*>(p), n); };
    const std::uint32_t n = std::uint32_t(tris.size());
    put(&n, 4);
    for (const auto& t : tris) {
        const Vec3d nn = cross(sub(g.positions[t[1]], g.positions[t[0]]), sub(g.positions[t[2]], g.positions[t[0]]));
        const double l = length(nn);
        float rec[12];
        for (int i = 0; i < 3; ++i) rec[i] = l > 0 ? float(nn[i] / l) : 0.0f;
        for (int c = 0; c < 3; ++c)
            for (int i = 0; i < 3; ++i) rec[3 + 3 * c + i] = float(g.positions[t[c]][i]);
        put(rec, sizeof rec);
        const std::uint16_t attr = 0;
        put(&attr, 2);
    }
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// === Variants

struct Input {
    std::string model, variant, path, note; ///< note: what the variant did
    std::size_t vertices = 0, faces = 0;
};

/// Writes variant @p variant of @p mesh (read from @p modelPath) into @p dir; returns its input.
Input makeVariant(const std::string& model, const std::string& modelPath, const io::RawGeometry& mesh,
                  const std::string& variant, const std::string& dir, const BenchOptions& o)
{
    Input in{model, variant, "", "", 0, 0};
    const std::string stem = dir + "/" + std::filesystem::path(model).stem().string() + "_" + variant;
    const double diag = bboxDiagonal(mesh);
    io::RawGeometry g;
    char note[160] = "";
    if (variant == "clean") {
        in.path = modelPath;
        g = mesh;
    } else if (variant == "points") {
        g = test::vertexPoints(mesh, false);
        writeXyz(in.path = stem + ".xyz", g);
    } else if (variant == "points_normals") {
        g = test::vertexPoints(mesh, true);
        io::writePly(in.path = stem + ".ply", g);
        std::snprintf(note, sizeof note, "area-weighted vertex normals");
    } else if (variant == "noisy") {
        g = noisyPointsOf(mesh, o.noise * diag, o.seed);
        writeXyz(in.path = stem + ".xyz", g);
        std::snprintf(note, sizeof note, "sigma %.3g%% of diagonal", 100 * o.noise);
    } else if (variant == "soup" || variant == "soup_obj") {
        g = test::makeSoup(mesh, o.seed);
        if (variant == "soup") writeStl(in.path = stem + ".stl", g);
        else io::writeObj(in.path = stem + ".obj", g);
        std::snprintf(note, sizeof note, "%s", variant == "soup" ? "binary STL (welded on reading)" : "unwelded OBJ");
    } else if (variant == "holed" || variant == "holed_large") {
        const double radius = variant == "holed" ? o.holeRadius : o.largeHoleRadius;
        std::size_t removed = 0;
        g = holedOf(mesh, o.holes, radius * diag, o.seed, removed);
        io::writeObj(in.path = stem + ".obj", g);
        std::snprintf(note, sizeof note, "%d holes r %.3g%%: -%zu faces", o.holes, 100 * radius, removed);
    } else if (variant == "cracked") {
        std::size_t edges = 0, dup = 0;
        g = crackedOf(mesh, o.crackLength * diag, o.seed, edges, dup);
        io::writeObj(in.path = stem + ".obj", g);
        std::snprintf(note, sizeof note, "%zu-edge crack, %zu vertices split", edges, dup);
    } else {
        throw std::runtime_error("unknown variant '" + variant + "'");
    }
    in.note = note;
    in.vertices = g.vertexCount();
    in.faces = g.faceCount();
    return in;
}

// === Running the CLI

struct Run {
    bool exited = false, timedOut = false;
    int exitCode = -1, signal = 0;
    double seconds = 0, cpuSeconds = 0, peakMb = 0;
    std::string out, errLine;
};

std::string readAll(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

/// The last non-empty line of @p text (the CLI's one error line).
std::string lastLine(const std::string& text)
{
    const std::size_t end = text.find_last_not_of("\r\n");
    if (end == std::string::npos) return "";
    const std::size_t nl = text.rfind('\n', end);
    const std::size_t begin = nl == std::string::npos ? 0 : nl + 1;
    return text.substr(begin, end + 1 - begin);
}

/// Runs `CLI ARGS...` (no shell) with stdout and stderr in @p stem.out / @p stem.err; wall time
/// from fork to reaping, CPU time and peak RSS from wait4. The child's ru_maxrss includes what
/// the forked copy of this process had resident before exec, so the bench keeps itself small
/// (a few MB, reported as bench_self_peak_mb) next to the CLI's own floor of about 64 MB.
Run runCli(const std::string& cli, const std::vector<std::string>& args, const std::string& stem, double timeout)
{
    Run r;
    const std::string outPath = stem + ".out", errPath = stem + ".err";
    std::vector<std::string> copy = args;
    std::string exe = cli;
    std::vector<char*> argv{exe.data()};
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    const auto t0 = Clock::now();
    const pid_t pid = ::fork();
    if (pid < 0) {
        r.errLine = std::string("fork failed: ") + std::strerror(errno);
        return r;
    }
    if (pid == 0) {
        const int o = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int e = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(o, 1);
        ::dup2(e, 2);
        ::execv(exe.c_str(), argv.data());
        ::_exit(127);
    }
    int status = 0;
    struct rusage ru {};
    for (auto pause = std::chrono::microseconds(500);; pause = std::min(pause * 2, std::chrono::microseconds(50000))) {
        const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
        if (w == pid) break;
        if (w < 0 && errno != EINTR) {
            r.errLine = std::string("wait4 failed: ") + std::strerror(errno);
            return r;
        }
        if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout) {
            ::kill(pid, SIGKILL);
            ::wait4(pid, &status, 0, &ru);
            r.timedOut = true;
            break;
        }
        std::this_thread::sleep_for(pause);
    }
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    r.cpuSeconds = double(ru.ru_utime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec) + double(ru.ru_stime.tv_sec) +
                   1e-6 * double(ru.ru_stime.tv_usec);
    r.peakMb = double(ru.ru_maxrss) / 1024.0; // Linux: KiB
    r.out = readAll(outPath);
    if (r.timedOut) {
        r.errLine = "timed out after " + std::to_string(int(timeout)) + " s (killed)";
    } else if (WIFEXITED(status)) {
        r.exited = true;
        r.exitCode = WEXITSTATUS(status);
        if (r.exitCode == 127) r.errLine = "could not execute " + cli;
        else if (r.exitCode != 0) r.errLine = lastLine(readAll(errPath));
    } else if (WIFSIGNALED(status)) {
        r.signal = WTERMSIG(status);
        r.errLine = std::string("killed by signal ") + std::to_string(r.signal) + " (" + strsignal(r.signal) + ")";
    }
    return r;
}

// === Rows and the report

struct Row {
    Input in;
    Run run;
    nlohmann::json result; ///< the CLI's JSON (null when it printed none)
    double timeRatio = std::numeric_limits<double>::quiet_NaN(), peakRatio = std::numeric_limits<double>::quiet_NaN();
    bool ok() const { return run.exited && run.exitCode == 0 && !result.is_null(); }
};

std::string fmt(const char* f, double v)
{
    if (!std::isfinite(v)) return "–";
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

std::string jsonText(const nlohmann::json& j, const char* key)
{
    if (j.is_null() || !j.contains(key)) return "–";
    const nlohmann::json& v = j[key];
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
    if (v.is_number_float()) return fmt("%.2f", v.get<double>());
    return v.dump();
}

double jsonNumber(const nlohmann::json& j, const char* key)
{
    if (j.is_null() || !j.contains(key) || !j[key].is_number()) return std::numeric_limits<double>::quiet_NaN();
    return j[key].get<double>();
}

std::string markdownTable(const std::vector<Row>& rows)
{
    std::string t = "| model | variant | input | exit | domain | valid | patches | E_angle_deg | seconds | × clean | "
                    "CPU s | peak MB | × clean | note |\n"
                    "|---|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const Row& r : rows) {
        const bool pts = r.in.faces == 0;
        const std::string input =
            std::to_string(r.in.vertices) + (pts ? " pts" : " V / " + std::to_string(r.in.faces) + " F");
        std::string note = r.ok() ? r.in.note : r.run.errLine;
        if (r.ok() && r.result.value("valid", true) == false)
            note = "invalid: " + r.result.value("invalid_reason", std::string("?")) + (note.empty() ? "" : "; " + note);
        std::replace(note.begin(), note.end(), '|', '/');
        const std::string exit = r.run.exited ? std::to_string(r.run.exitCode) : r.run.timedOut ? "timeout" : "signal";
        const std::string timeGoal = std::isfinite(r.timeRatio) && r.timeRatio > 2.0 ? " ✗" : "";
        t += "| " + std::filesystem::path(r.in.model).filename().string() + " | " + r.in.variant + " | " + input +
             " | " + exit + " | " + jsonText(r.result, "domain") + " | " + jsonText(r.result, "valid") + " | " +
             jsonText(r.result, "patches") + " | " + jsonText(r.result, "E_angle_deg") + " | " +
             fmt("%.2f", r.run.seconds) + " | " + fmt("%.2f", r.timeRatio) + timeGoal + " | " +
             fmt("%.1f", r.run.cpuSeconds) + " | " + fmt("%.0f", r.run.peakMb) + " | " + fmt("%.2f", r.peakRatio) +
             " | " + note + " |\n";
    }
    return t;
}

void writeCsvReport(const std::string& path, const std::vector<Row>& rows)
{
    std::ofstream f(path);
    f << "model,variant,input,input_vertices,input_faces,exit_code,signal,timed_out,error,domain,valid,invalid_reason,"
         "patches,quads,samples,E_angle_deg,E_final,folds,flipped_quads,seconds,cpu_seconds,peak_rss_mb,"
         "json_peak_rss_mb,time_ratio,peak_ratio,note\n";
    auto q = [](std::string s) {
        std::string o = "\"";
        for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
        return o + "\"";
    };
    auto num = [](double v) { return std::isfinite(v) ? fmt("%.6g", v) : std::string(); };
    for (const Row& r : rows) {
        const nlohmann::json& j = r.result;
        f << q(r.in.model) << ',' << r.in.variant << ',' << q(r.in.path) << ',' << r.in.vertices << ',' << r.in.faces
          << ',' << r.run.exitCode << ',' << r.run.signal << ',' << (r.run.timedOut ? 1 : 0) << ',' << q(r.run.errLine)
          << ',' << (j.is_null() ? "" : j.value("domain", "")) << ','
          << (j.is_null() || !j.contains("valid") ? "" : j["valid"].get<bool>() ? "true" : "false") << ','
          << q(j.is_null() ? "" : j.value("invalid_reason", "")) << ',' << num(jsonNumber(j, "patches")) << ','
          << num(jsonNumber(j, "quads")) << ',' << num(jsonNumber(j, "samples")) << ','
          << num(jsonNumber(j, "E_angle_deg")) << ',' << num(jsonNumber(j, "E_final")) << ','
          << num(jsonNumber(j, "folds")) << ',' << num(jsonNumber(j, "flipped_quads")) << ',' << num(r.run.seconds)
          << ',' << num(r.run.cpuSeconds) << ',' << num(r.run.peakMb) << ',' << num(jsonNumber(j, "peak_rss_mb"))
          << ',' << num(r.timeRatio) << ',' << num(r.peakRatio) << ',' << q(r.in.note) << '\n';
    }
}

double selfPeakMb()
{
    struct rusage u {};
    ::getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

std::vector<std::string> splitList(const std::string& s, char sep)
{
    std::vector<std::string> out;
    std::stringstream in(s);
    for (std::string item; std::getline(in, item, sep);)
        if (!item.empty()) out.push_back(item);
    return out;
}

std::string resolveModel(const std::string& dataDir, const std::string& m)
{
    namespace fs = std::filesystem;
    if (m.find('/') == std::string::npos && fs::exists(dataDir + "/clean/" + m)) return dataDir + "/clean/" + m;
    if (fs::exists(dataDir + "/" + m)) return dataDir + "/" + m;
    return m;
}

} // namespace

int main(int argc, char** argv)
{
    BenchOptions o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "quadcrust_layout_bench: missing value for %s\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--out") o.outDir = next();
        else if (a == "--data") o.dataDir = next();
        else if (a == "--cli") o.cli = next();
        else if (a == "--models") o.models = splitList(next(), ',');
        else if (a == "--variants") o.variants = splitList(next(), ',');
        else if (a == "--threads") o.threads = std::atoi(next().c_str());
        else if (a == "--timeout") o.timeout = std::atof(next().c_str());
        else if (a == "--repeat") o.repeat = std::max(1, std::atoi(next().c_str()));
        else if (a == "--seed") o.seed = std::strtoull(next().c_str(), nullptr, 10);
        else if (a == "--noise") o.noise = std::atof(next().c_str());
        else if (a == "--holes") o.holes = std::atoi(next().c_str());
        else if (a == "--hole-radius") o.holeRadius = std::atof(next().c_str());
        else if (a == "--large-hole-radius") o.largeHoleRadius = std::atof(next().c_str());
        else if (a == "--crack-length") o.crackLength = std::atof(next().c_str());
        else if (a == "--layout-args") o.layoutArgs = splitList(next(), ' ');
        else {
            std::fprintf(a == "--help" ? stdout : stderr,
                         "usage: %s [--out DIR] [--models a.off,b.ply] [--variants clean,points,points_normals,noisy,"
                         "soup,soup_obj,holed,holed_large,cracked] [--cli PATH] [--data DIR] [--threads N] "
                         "[--timeout S] "
                         "[--repeat N] [--seed S] [--noise F] [--holes K] [--hole-radius F] [--large-hole-radius F] "
                         "[--crack-length F] "
                         "[--layout-args \"ARGS\"]\n",
                         argv[0]);
            return a == "--help" ? 0 : 2;
        }
    }
    namespace fs = std::filesystem;
    const std::string inputsDir = o.outDir + "/inputs", runsDir = o.outDir + "/runs";
    fs::create_directories(inputsDir);
    fs::create_directories(runsDir);

    // === Write every variant first (then nothing large stays in this process)
    std::vector<Row> rows;
    for (const std::string& model : o.models) {
        const std::string path = resolveModel(o.dataDir, model);
        io::RawGeometry mesh;
        try {
            mesh = io::read(path);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "quadcrust_layout_bench: %s: %s\n", path.c_str(), e.what());
            return 3;
        }
        for (const std::string& variant : o.variants) {
            Row r;
            try {
                r.in = makeVariant(model, path, mesh, variant, inputsDir, o);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "quadcrust_layout_bench: %s %s: %s\n", model.c_str(), variant.c_str(), e.what());
                return 2;
            }
            rows.push_back(std::move(r));
        }
    }

    // === Run them (the meshes are gone; give their pages back so that the forked children,
    // whose ru_maxrss counts what the copy of this process held before exec, start small)
    ::malloc_trim(0);
    std::fprintf(stderr, "quadcrust_layout_bench: %zu runs of %s, %d threads, into %s\n", rows.size() * o.repeat,
                 o.cli.c_str(), o.threads, o.outDir.c_str());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        Row& r = rows[i];
        const std::string stem = runsDir + "/" + fs::path(r.in.model).stem().string() + "_" + r.in.variant;
        std::vector<std::string> args = {"--threads", std::to_string(o.threads), "layout", r.in.path,
                                         "-o", stem + "_layout.obj", "--quads", stem + "_quads.obj", "--json",
                                         "--quiet"};
        args.insert(args.end(), o.layoutArgs.begin(), o.layoutArgs.end());
        for (int k = 0; k < o.repeat; ++k) {
            Run run = runCli(o.cli, args, stem, o.timeout);
            if (k == 0 || run.seconds < r.run.seconds) r.run = std::move(run);
        }
        r.result = nullptr;
        if (r.run.exited && r.run.exitCode == 0) {
            try {
                r.result = nlohmann::json::parse(r.run.out);
            } catch (const std::exception& e) {
                r.run.errLine = std::string("exit 0 but no JSON on stdout: ") + e.what();
            }
        }
        std::fprintf(stderr, "[%zu/%zu] %s %s: %s, %.2f s, %.0f MB%s%s\n", i + 1, rows.size(), r.in.model.c_str(),
                     r.in.variant.c_str(),
                     r.run.exited ? ("exit " + std::to_string(r.run.exitCode)).c_str() : "no exit", r.run.seconds,
                     r.run.peakMb, r.run.errLine.empty() ? "" : ": ", r.run.errLine.c_str());
    }

    // === Ratios against the clean run of the same model
    for (Row& r : rows) {
        const auto clean = std::find_if(rows.begin(), rows.end(), [&](const Row& c) {
            return c.in.model == r.in.model && c.in.variant == "clean";
        });
        if (clean == rows.end() || !clean->ok() || !r.ok()) continue;
        r.timeRatio = r.run.seconds / clean->run.seconds;
        r.peakRatio = r.run.peakMb / clean->run.peakMb;
    }

    // === Report
    const std::string table = markdownTable(rows);
    std::size_t withRatio = 0, met = 0;
    std::string missed;
    for (const Row& r : rows)
        if (r.in.variant != "clean" && std::isfinite(r.timeRatio)) {
            ++withRatio;
            if (r.timeRatio <= 2.0) ++met;
            else missed += (missed.empty() ? "" : ", ") + fs::path(r.in.model).filename().string() + " " + r.in.variant;
        }
    std::size_t failed = 0;
    for (const Row& r : rows) failed += r.ok() ? 0 : 1;
    char summary[512];
    std::snprintf(summary, sizeof summary,
                  "Goal ≤ 2× the clean mesh's time: met by %zu of %zu successful variant runs%s%s. Failed runs: %zu "
                  "of %zu. Peak = child's ru_maxrss (wait4); this process' own peak %.1f MB is a floor.\n",
                  met, withRatio, missed.empty() ? "" : "; missed: ", missed.c_str(), failed, rows.size(),
                  selfPeakMb());
    std::printf("%s\n%s", table.c_str(), summary);

    std::ofstream(o.outDir + "/layout_bench.md") << table << "\n" << summary;
    writeCsvReport(o.outDir + "/layout_bench.csv", rows);
    nlohmann::json all = nlohmann::json::array();
    for (const Row& r : rows) {
        nlohmann::json j = {{"model", r.in.model},
                            {"variant", r.in.variant},
                            {"input", r.in.path},
                            {"input_vertices", r.in.vertices},
                            {"input_faces", r.in.faces},
                            {"note", r.in.note},
                            {"exit_code", r.run.exitCode},
                            {"signal", r.run.signal},
                            {"timed_out", r.run.timedOut},
                            {"error", r.run.errLine},
                            {"seconds", r.run.seconds},
                            {"cpu_seconds", r.run.cpuSeconds},
                            {"peak_rss_mb", r.run.peakMb},
                            {"result", r.result}};
        if (std::isfinite(r.timeRatio)) j["time_ratio"] = r.timeRatio;
        if (std::isfinite(r.peakRatio)) j["peak_ratio"] = r.peakRatio;
        all.push_back(std::move(j));
    }
    const nlohmann::json doc = {{"cli", o.cli},
                                {"threads", o.threads},
                                {"seed", o.seed},
                                {"noise", o.noise},
                                {"holes", o.holes},
                                {"hole_radius", o.holeRadius},
                                {"large_hole_radius", o.largeHoleRadius},
                                {"crack_length", o.crackLength},
                                {"bench_self_peak_mb", selfPeakMb()},
                                {"runs", all}};
    std::ofstream(o.outDir + "/layout_bench.json") << doc.dump(2) << "\n";
    return 0;
}
