// SPDX-License-Identifier: MPL-2.0
/// @file bad_input_test.cpp
/// @brief A bad-input corpus, generated here, run through every command of the CLI (issue [R]):
/// truncated files of every format at many offsets, wrong counts, indices out of range, NaN and
/// infinite coordinates, enormous and tiny coordinates, all points identical, one point, one
/// triangle, zero-area faces, and headers claiming 2^31 or more elements.
///
/// The contract each run must keep (CLI.md): exit 0 with a complete, valid output; or exit 3
/// (input) / 2 (usage) with exactly one stderr line `quadcrust: error: ...` and no output file.
/// Never a signal, never exit 1 for bad input, never a hang (each run has a time limit), never a
/// temporary file left in the output folder. A command added later is one row of kCommands.
#include "io/errors.h"
#include "io/image.h"
#include "io/read.h"
#include "tests/support/test_data.h"
#include "tests/tools/cli_runner.h"
#include "voxel/crust_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using quadcrust::test::describe;
using quadcrust::test::listDir;
using quadcrust::test::readFile;
using quadcrust::test::runCliTimed;
using quadcrust::test::tempDir;

namespace {

// === The geometry a case is made of, and one writer per format
//
// Writing the files here (rather than through io/write.h) keeps every byte under the test's
// control, so a case can break exactly one thing.

using P3 = std::array<double, 3>;
struct Geo {
    std::vector<P3> v;
    std::vector<std::vector<long long>> f; ///< 0-based corners; may be out of range on purpose
};

/// An octahedron: closed, manifold, genus 0 — every command accepts it.
Geo octahedron()
{
    Geo g;
    g.v = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    g.f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    return g;
}

std::string num(double x)
{
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", x);
    return b;
}

std::string obj(const Geo& g)
{
    std::string s = "# bad-input corpus\n";
    for (const auto& p : g.v) s += "v " + num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
    for (const auto& f : g.f) {
        s += "f";
        for (long long i : f) s += " " + std::to_string(i >= 0 ? i + 1 : i);
        s += "\n";
    }
    return s;
}

std::string off(const Geo& g)
{
    std::string s = "OFF\n" + std::to_string(g.v.size()) + " " + std::to_string(g.f.size()) + " 0\n";
    for (const auto& p : g.v) s += num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
    for (const auto& f : g.f) {
        s += std::to_string(f.size());
        for (long long i : f) s += " " + std::to_string(i);
        s += "\n";
    }
    return s;
}

std::string plyAscii(const Geo& g)
{
    std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(g.v.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(g.f.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& p : g.v) s += num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
    for (const auto& f : g.f) {
        s += std::to_string(f.size());
        for (long long i : f) s += " " + std::to_string(i);
        s += "\n";
    }
    return s;
}

template <typename T>
void put(std::string& s, T x)
{
    char b[sizeof(T)];
    std::memcpy(b, &x, sizeof(T));
    s.append(b, sizeof(T)); // the test machines are little-endian, as the formats below say
}

/// Binary little-endian PLY with double coordinates (so 1e300 stays 1e300) and uint32 indices.
std::string plyBinary(const Geo& g)
{
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(g.v.size()) +
                    "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                    std::to_string(g.f.size()) + "\nproperty list uchar uint vertex_indices\nend_header\n";
    for (const auto& p : g.v)
        for (double c : p) put(s, c);
    for (const auto& f : g.f) {
        put(s, static_cast<std::uint8_t>(f.size()));
        for (long long i : f) put(s, static_cast<std::uint32_t>(i));
    }
    return s;
}

P3 corner(const Geo& g, long long i)
{
    return i >= 0 && std::size_t(i) < g.v.size() ? g.v[std::size_t(i)] : P3{0, 0, 0};
}

std::string stlAscii(const Geo& g)
{
    std::string s = "solid corpus\n";
    for (const auto& f : g.f) {
        s += " facet normal 0 0 0\n  outer loop\n";
        for (long long i : f) {
            const P3 p = corner(g, i);
            s += "   vertex " + num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
        }
        s += "  endloop\n endfacet\n";
    }
    return s + "endsolid corpus\n";
}

std::string stlBinary(const Geo& g)
{
    std::string s(80, ' ');
    s.replace(0, 12, "solid corpus"); // binary files often start so; size decides the format
    put(s, static_cast<std::uint32_t>(g.f.size()));
    for (const auto& f : g.f) {
        for (int k = 0; k < 3; ++k) put(s, 0.0f);
        for (int k = 0; k < 3; ++k) {
            const P3 p = corner(g, k < int(f.size()) ? f[std::size_t(k)] : -1);
            for (double c : p) put(s, static_cast<float>(c));
        }
        put(s, std::uint16_t(0));
    }
    return s;
}

std::string xyz(const Geo& g)
{
    std::string s;
    for (const auto& p : g.v) s += num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
    return s;
}

std::string pcdHeader(std::size_t n, const std::string& data)
{
    const std::string c = std::to_string(n);
    return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
           "COUNT 1 1 1\nWIDTH " + c + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + c + "\nDATA " + data + "\n";
}

std::string pcdAscii(const Geo& g)
{
    std::string s = pcdHeader(g.v.size(), "ascii");
    for (const auto& p : g.v) s += num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
    return s;
}

std::string pcdBinary(const Geo& g)
{
    std::string s = pcdHeader(g.v.size(), "binary");
    for (const auto& p : g.v)
        for (double c : p) put(s, static_cast<float>(c));
    return s;
}

/// One writer per format variant; `ext` is the file extension the CLI dispatches on.
struct Format {
    std::string name, ext;
    std::function<std::string(const Geo&)> write;
    bool faces; ///< the format stores faces (so index cases apply)
};
const std::vector<Format>& formats()
{
    static const std::vector<Format> f = {
        {"obj", "obj", obj, true},           {"off", "off", off, true},
        {"ply_ascii", "ply", plyAscii, true}, {"ply_binary", "ply", plyBinary, true},
        {"stl_ascii", "stl", stlAscii, true}, {"stl_binary", "stl", stlBinary, true},
        {"xyz", "xyz", xyz, false},          {"pcd_ascii", "pcd", pcdAscii, false},
        {"pcd_binary", "pcd", pcdBinary, false},
    };
    return f;
}

// === The corpus

struct Case {
    std::string name, ext, bytes;
};

void addForAllFormats(std::vector<Case>& cases, const std::string& what, const Geo& g, bool needsFaces = false)
{
    for (const auto& f : formats())
        if (!needsFaces || f.faces) cases.push_back({f.name + "_" + what, f.ext, f.write(g)});
}

std::vector<Case> makeCorpus()
{
    std::vector<Case> cases;
    const Geo base = octahedron();
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();

    // --- Valid files first: every command must accept them (proves the runs can succeed).
    addForAllFormats(cases, "valid", base);

    // --- Truncations at many offsets: inside the header, at its end, inside records.
    for (const auto& f : formats()) {
        const std::string full = f.write(base);
        std::vector<std::size_t> cuts = {0, 1, 2, 3, 5, 8, 13, 21, 34, 55, 84, 85, 89};
        for (std::size_t k = 1; k < 12; ++k) cuts.push_back(full.size() * k / 12);
        const auto hdr = full.find("end_header\n");
        if (hdr != std::string::npos) cuts.insert(cuts.end(), {hdr + 5, hdr + 11, hdr + 12, hdr + 13});
        const auto data = full.find("DATA ");
        if (data != std::string::npos) cuts.insert(cuts.end(), {data + 3, data + 8, data + 12});
        cuts.push_back(full.size() - 1);
        std::sort(cuts.begin(), cuts.end());
        cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
        for (std::size_t c : cuts)
            if (c < full.size()) cases.push_back({f.name + "_truncated_at_" + std::to_string(c), f.ext, full.substr(0, c)});
    }

    // --- Coordinates out of the ordinary.
    Geo g = base;
    g.v[3][1] = nan;
    addForAllFormats(cases, "nan_coordinate", g);
    g = base;
    g.v[2][0] = inf;
    addForAllFormats(cases, "inf_coordinate", g);
    g = base;
    g.v[5][2] = -inf;
    addForAllFormats(cases, "minus_inf_coordinate", g);
    g = base;
    for (auto& p : g.v)
        for (double& c : p) c *= 1e300;
    addForAllFormats(cases, "coordinates_1e300", g);
    g = base;
    for (auto& p : g.v)
        for (double& c : p) c *= 1.7e308; // the extent (max - min) overflows to inf
    addForAllFormats(cases, "extent_overflows", g);
    g = base;
    for (auto& p : g.v)
        for (double& c : p) c = c * 1e-300 + 1e10; // a bbox far below the coordinates' precision
    addForAllFormats(cases, "tiny_extent_far_away", g);
    g = base;
    for (auto& p : g.v)
        for (double& c : p) c *= 1e-310; // subnormal
    addForAllFormats(cases, "subnormal_coordinates", g);
    for (double scale : {1e-4, 1e40}) { // below OpenVDB's smallest voxel at 32³; beyond squared lengths' range
        g = base;
        for (auto& p : g.v)
            for (double& c : p) c *= scale;
        addForAllFormats(cases, "scaled_by_" + num(scale), g);
    }
    g = base;
    for (auto& p : g.v) p = {0.5, -2, 3};
    addForAllFormats(cases, "all_points_identical", g);
    g = base;
    g.v = {{1, 2, 3}};
    g.f.clear();
    addForAllFormats(cases, "one_point", g);
    g.v.clear();
    addForAllFormats(cases, "no_points", g);
    g = base;
    g.v.resize(3);
    g.f = {{0, 1, 2}};
    addForAllFormats(cases, "one_triangle", g);
    g = base;
    for (std::size_t i = 0; i < g.v.size(); ++i) g.v[i] = {double(i), 2.0 * double(i), -double(i)};
    addForAllFormats(cases, "collinear_zero_area_faces", g);
    g = base;
    g.f.push_back({0, 0, 0});
    g.f.push_back({1, 2, 1});
    addForAllFormats(cases, "some_zero_area_faces", g);
    g = base;
    g.f.insert(g.f.end(), base.f.begin(), base.f.end());
    addForAllFormats(cases, "every_face_twice", g, true);

    // --- Indices out of range (formats with faces; STL has no indices, so only its writer's
    //     zero corner shows up, which is fine).
    for (long long bad : {6LL, 7LL, 1000000LL, 4294967295LL, 4294967296LL, -1LL, -7LL}) {
        g = base;
        g.f[2][1] = bad;
        for (const auto& f : formats())
            if (f.faces && f.name.rfind("stl", 0) != 0)
                cases.push_back({f.name + "_index_" + std::to_string(bad), f.ext, f.write(g)});
    }
    g = base;
    g.f.push_back({});
    g.f.push_back({0});
    g.f.push_back({0, 1});
    cases.push_back({"obj_short_faces", "obj", obj(g)});
    cases.push_back({"off_short_faces", "off", off(g)});
    cases.push_back({"ply_ascii_short_faces", "ply", plyAscii(g)});
    cases.push_back({"ply_binary_short_faces", "ply", plyBinary(g)});
    g = base;
    g.f.push_back({});
    for (int i = 0; i < 250; ++i) g.f.back().push_back(i % 6);
    cases.push_back({"off_face_of_250_corners", "off", off(g)});
    cases.push_back({"ply_binary_face_of_250_corners", "ply", plyBinary(g)});
    cases.push_back({"obj_index_zero", "obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"});
    cases.push_back({"obj_index_huge", "obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n"});
    cases.push_back({"obj_relative_past_start", "obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"});
    cases.push_back({"obj_face_before_vertices", "obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"});

    // --- Wrong counts.
    const std::string offBody = off(base).substr(std::string("OFF\n6 8 0\n").size());
    for (const char* counts : {"7 8 0", "5 8 0", "6 9 0", "6 7 0", "0 8 0", "6 0 0", "-1 8 0", "6 -8 0", "6", "x y z"})
        cases.push_back({std::string("off_counts_") + counts, "off", "OFF\n" + std::string(counts) + "\n" + offBody});
    {
        const std::string ply = plyAscii(base);
        for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
                 {"element vertex 6", "element vertex 7"}, {"element vertex 6", "element vertex 5"},
                 {"element face 8", "element face 9"},     {"element face 8", "element face 7"},
                 {"element vertex 6", "element vertex -6"}, {"element vertex 6", "element vertex 0"}}) {
            std::string s = ply;
            s.replace(s.find(from), from.size(), to);
            cases.push_back({"ply_ascii_" + to, "ply", s});
        }
        const std::string bin = plyBinary(base);
        for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
                 {"element vertex 6", "element vertex 7"}, {"element vertex 6", "element vertex 5"},
                 {"element face 8", "element face 9"},     {"element face 8", "element face 7"},
                 {"property list uchar uint", "property list uint uint"},
                 {"property double x", "property double x\nproperty list uchar float junk"}}) {
            std::string s = bin;
            s.replace(s.find(from), from.size(), to);
            cases.push_back({"ply_binary_" + to, "ply", s});
        }
        std::string s = bin; // one face says it has 255 corners
        s[s.find("end_header\n") + 11 + 6 * 24] = char(255);
        cases.push_back({"ply_binary_list_count_255", "ply", s});
    }
    for (std::uint32_t n : {7u, 9u, 0u, 1u}) {
        std::string s = stlBinary(base);
        std::memcpy(&s[80], &n, 4);
        cases.push_back({"stl_binary_count_" + std::to_string(n), "stl", s});
    }
    {
        std::string s = stlAscii(base);
        const std::string v = s.substr(s.find("   vertex"), s.find("\n", s.find("   vertex")) - s.find("   vertex") + 1);
        std::string four = s, two = s;
        four.insert(four.find("  endloop"), v);
        two.erase(two.find("   vertex"), v.size());
        cases.push_back({"stl_ascii_four_corners", "stl", four});
        cases.push_back({"stl_ascii_two_corners", "stl", two});
        std::string noEnd = s;
        noEnd.erase(noEnd.find("  endloop"), 10);
        cases.push_back({"stl_ascii_no_endloop", "stl", noEnd});
    }
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {"POINTS 6", "POINTS 7"}, {"POINTS 6", "POINTS 5"}, {"WIDTH 6", "WIDTH 3"},
             {"HEIGHT 1", "HEIGHT 0"}, {"SIZE 4 4 4", "SIZE 4 4"}, {"TYPE F F F", "TYPE F F I"},
             {"SIZE 4 4 4", "SIZE 8 8 8"}}) {
        for (const auto& [kind, s0] : std::vector<std::pair<std::string, std::string>>{
                 {"ascii", pcdAscii(base)}, {"binary", pcdBinary(base)}}) {
            std::string s = s0;
            s.replace(s.find(from), from.size(), to);
            cases.push_back({"pcd_" + kind + "_" + to, "pcd", s});
        }
    }
    cases.push_back({"xyz_ragged_rows", "xyz", "0 0 0\n1 0\n0 1 0 5\n0 0 1\n"});
    cases.push_back({"xyz_words", "xyz", "x y z\nfoo bar baz\n"});

    // --- Headers claiming 2^31 (2 GB and more) elements in a tiny file.
    for (const char* big : {"2147483648", "4294967295", "4294967296", "18446744073709551615", "99999999999999999999999"}) {
        const std::string b = big;
        cases.push_back({"off_claims_" + b + "_vertices", "off", "OFF\n" + b + " 8 0\n" + offBody});
        cases.push_back({"off_claims_" + b + "_faces", "off", "OFF\n6 " + b + " 0\n" + offBody});
        for (const auto& [kind, s0] : std::vector<std::pair<std::string, std::string>>{
                 {"ascii", plyAscii(base)}, {"binary", plyBinary(base)}}) {
            std::string v = s0, f = s0;
            v.replace(v.find("element vertex 6"), 16, "element vertex " + b);
            f.replace(f.find("element face 8"), 14, "element face " + b);
            cases.push_back({"ply_" + kind + "_claims_" + b + "_vertices", "ply", v});
            cases.push_back({"ply_" + kind + "_claims_" + b + "_faces", "ply", f});
        }
        for (const auto& [kind, s0] : std::vector<std::pair<std::string, std::string>>{
                 {"ascii", pcdAscii(base)}, {"binary", pcdBinary(base)}}) {
            std::string s = s0;
            s.replace(s.find("WIDTH 6"), 7, "WIDTH " + b);
            s.replace(s.find("POINTS 6"), 8, "POINTS " + b);
            cases.push_back({"pcd_" + kind + "_claims_" + b + "_points", "pcd", s});
        }
    }
    {
        std::string s = offBody;
        s = "OFF\n6 1 0\n" + s.substr(0, s.find("3 0 2 4")) + "2147483647 0 1 2\n";
        cases.push_back({"off_face_claims_2147483647_corners", "off", s});
        std::string p = plyBinary(base);
        p.replace(p.find("property list uchar uint"), 24, "property list uint uint");
        std::string rebuilt = p.substr(0, p.find("end_header\n") + 11) +
                              p.substr(p.find("end_header\n") + 11, 6 * 24);
        put(rebuilt, std::uint32_t(0x80000000u));
        rebuilt += std::string(12, '\0');
        cases.push_back({"ply_binary_face_claims_2147483648_corners", "ply", rebuilt});
    }
    for (std::uint32_t n : {0x80000000u, 0xffffffffu, 42949672u}) {
        std::string s = stlBinary(base);
        std::memcpy(&s[80], &n, 4);
        cases.push_back({"stl_binary_claims_" + std::to_string(n), "stl", s});
    }

    // --- Not the format at all.
    for (const auto& ext : {"obj", "off", "ply", "stl", "xyz", "pcd"}) {
        cases.push_back({std::string("empty_") + ext, ext, ""});
        cases.push_back({std::string("blank_") + ext, ext, "\n\n   \n\t\n"});
        std::string junk;
        for (int i = 0; i < 300; ++i) junk += char((i * 131 + 7) % 256);
        cases.push_back({std::string("binary_junk_") + ext, ext, junk});
        cases.push_back({std::string("nul_bytes_") + ext, ext, std::string(100, '\0')});
    }
    // Names become file names: letters, digits and '_' only.
    for (auto& c : cases)
        for (char& ch : c.name)
            if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return cases;
}

// === The commands, one row each

/// How to check the output a successful run wrote.
/// LayoutParam: `layout` stage 3 run with --json; the layout OBJ reads back, and the --param OBJ
/// ("{out2}") is there and reads back exactly when the JSON says the layout is valid (stage 3
/// parameterises valid layouts only).
/// LayoutQuads: the same with --quads; the quad OBJ ("{out2}") is there exactly when the JSON
/// names it (a valid layout whose extraction did not fail), its faces are all quads and as many
/// as the JSON's "quads".
/// LayoutPoints: `layout --domain points --json`; the layout OBJ reads back and the JSON names a
/// point domain: "points", or "crust" where the input's vertices do not close (--help), never
/// "mesh".
enum class Output { None, Vdb, Txt, Ply, LayoutParam, LayoutQuads, LayoutPoints };

struct Command {
    std::string name;
    std::vector<std::string> args; ///< "{in}", "{out}" and "{out2}" are substituted
    std::string outputName;        ///< file written in the run's own folder ("" = none)
    Output output;
    bool takesPointClouds;         ///< must accept the valid point clouds of the corpus
    /// Largest distance allowed at the source vertex, as a fraction of the longest bbox side:
    /// 0 on the mesh; on the crust two voxels, since values are interpolated from the nodes.
    double sourceTolerance = 0;
    std::string secondOutputName = {}; ///< "{out2}": a second file in the same folder ("" = none)
    /// Only these cases (by name), for rows whose runs cost a whole layout each; empty = the
    /// usual selection (corpusOnDisk).
    std::vector<std::string> sample = {};
};

/// The sample of the layout rows beyond stage 3 on the mesh: the valid file of each format, the
/// truncation that leaves an open mesh of six faces, four degenerate geometries the reader
/// accepts, and two files it rejects (every command reads its input first, so the other rows
/// cover the reader's error path).
const std::vector<std::string> kLayoutSample = {
    "obj_valid", "off_valid", "ply_binary_valid", "stl_binary_valid", "xyz_valid", "pcd_binary_valid",
    "obj_truncated_at_78", "obj_one_triangle", "off_all_points_identical", "ply_ascii_collinear_zero_area_faces",
    "xyz_one_point", "obj_index_7", "ply_binary_claims_2147483648_faces"};

// Every command that exists; a new command is one more row.
const std::vector<Command> kCommands = {
    {"info", {"info", "{in}", "--json"}, "", Output::None, true},
    // The corpus's 6-point cloud is as sparse as it is wide: its automatic gap width needs more
    // dilation steps than the 32-cell grid has, which voxelize refuses (exit 3).
    {"voxelize", {"voxelize", "{in}", "--resolution", "32", "-o", "{out}"}, "x.vdb", Output::Vdb, false},
    {"distance", {"distance", "{in}", "--domain", "mesh", "--source-vertex", "0", "-o", "{out}"}, "x.txt", Output::Txt, false},
    {"distance_crust", {"distance", "{in}", "--resolution", "32", "--source-vertex", "0", "-o", "{out}"}, "x.txt", Output::Txt, false, 2.0 / 32},
    {"field", {"field", "{in}", "-o", "{out}"}, "x.ply", Output::Ply, false},
    // Fixed points: vertices of the corpus's octahedron. Damaged inputs elsewhere in space give
    // "farther than 2 voxels from the crust" (exit 3).
    {"path", {"path", "{in}", "--resolution", "32", "--from", "1,0,0", "--to", "0,0,1", "-o", "{out}"}, "x.obj", Output::Ply, false},
    {"param", {"param", "{in}", "--resolution", "32", "--center", "1,0,0", "-o", "{out}"}, "x.ply", Output::Ply, false},
    // "{png}": a small valid decal image (decalImage()), so only the geometry is damaged.
    {"decal", {"decal", "{in}", "--image", "{png}", "--resolution", "32", "--center", "1,0,0", "-o", "{out}"}, "x.ply", Output::Ply, false},
    // Stage 2 takes clean closed manifold meshes only; everything else is exit 3.
    {"layout", {"layout", "{in}", "--stage", "connectivity", "-o", "{out}"}, "x.obj", Output::Ply, false},
    // Stage 3 (the default), also writing the parameterisation. The point clouds of the corpus
    // take the point domain; what it cannot mesh is exit 3.
    {"layout_embedding", {"layout", "{in}", "-o", "{out}", "--param", "{out2}", "--json"}, "x.obj",
     Output::LayoutParam, false, 0, "p.obj"},
    // Stage 3 with the quad mesh, and stage 3 on the point domain (which also takes the meshes
    // of the corpus, as points). A run costs a whole layout, so they run kLayoutSample only.
    {"layout_quads", {"layout", "{in}", "-o", "{out}", "--quads", "{out2}", "--json"}, "x.obj", Output::LayoutQuads,
     false, 0, "q.obj", kLayoutSample},
    {"layout_points", {"layout", "{in}", "--domain", "points", "-o", "{out}", "--json"}, "x.obj", Output::LayoutPoints,
     false, 0, "", kLayoutSample},
};

/// A valid 4×4 RGBA PNG for the decal row, written once.
const std::string& decalImage()
{
    static const std::string path = [] {
        quadcrust::io::Image img(4, 4, 0xd04080ffu);
        const std::string p = tempDir() + "/bad_input_decal.png";
        quadcrust::io::writePng(p, img);
        return p;
    }();
    return path;
}

/// Test names and failure messages show the command's name, not its bytes.
void PrintTo(const Command& c, std::ostream* os) { *os << c.name; }

constexpr double kTimeoutSeconds = 20;

std::size_t lineCount(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

/// What the test itself reads from @p path: the vertex count, or nullopt if it is bad input.
std::optional<std::size_t> vertexCountOf(const std::string& path, double* longestSide = nullptr)
{
    try {
        const auto g = quadcrust::io::read(path);
        if (longestSide) {
            *longestSide = 0;
            for (int a = 0; a < 3; ++a) {
                double lo = g.positions.empty() ? 0 : g.positions[0][a], hi = lo;
                for (const auto& p : g.positions) lo = std::min(lo, p[a]), hi = std::max(hi, p[a]);
                *longestSide = std::max(*longestSide, hi - lo);
            }
        }
        return g.vertexCount();
    } catch (const quadcrust::InputError&) {
        return std::nullopt;
    }
}

/// "" if @p path reads back as geometry with vertices, all finite; else what is wrong.
std::string checkGeometryFile(const std::string& path)
{
    try {
        const auto g = quadcrust::io::read(path);
        if (g.vertexCount() == 0) return "empty output";
        for (const auto& p : g.positions)
            for (int c = 0; c < 3; ++c)
                if (!std::isfinite(p[c])) return "non-finite position in the output";
    } catch (const std::exception& e) {
        return std::string("output does not read back: ") + e.what();
    }
    return {};
}

/// The files a successful run of @p cmd must leave in its output folder, sorted; @p stdoutText
/// says (for LayoutParam) whether the parameterisation was written.
std::vector<std::string> expectedOutputs(const Command& cmd, const std::string& stdoutText)
{
    std::vector<std::string> names;
    if (!cmd.outputName.empty()) names.push_back(cmd.outputName);
    if (!cmd.secondOutputName.empty()) {
        bool written = true;
        if (cmd.output == Output::LayoutParam || cmd.output == Output::LayoutQuads) {
            try {
                const auto j = nlohmann::json::parse(stdoutText);
                written = cmd.output == Output::LayoutParam ? j.value("valid", false) : j.contains("quad_mesh");
            } catch (const std::exception&) {
                written = false; // checkOutput reports the unparsable JSON
            }
        }
        if (written) names.push_back(cmd.secondOutputName);
    }
    std::sort(names.begin(), names.end());
    return names;
}

/// Checks that a successful run's output is complete and valid; "" if so, else what is wrong.
std::string checkOutput(const Command& cmd, const std::string& out, const std::string& stdoutText,
                        const std::string& input, const std::string& out2 = {})
{
    switch (cmd.output) {
    case Output::None:
        try {
            const auto j = nlohmann::json::parse(stdoutText);
            if (!j.is_object()) return "--json printed no object";
            const auto n = vertexCountOf(input);
            if (!n) return "command accepted an input the reader rejects";
            if (j.contains("vertices") && j["vertices"] != *n)
                return "info reports " + j["vertices"].dump() + " vertices, the reader " + std::to_string(*n);
        } catch (const std::exception& e) {
            return std::string("--json output does not parse: ") + e.what();
        }
        return {};
    case Output::Vdb:
        try {
            const auto f = quadcrust::voxel::readCrustVdb(out);
            if (f.crust.solidCount() == 0) return "crust without solid cells";
        } catch (const std::exception& e) {
            return std::string("crust does not read back: ") + e.what();
        }
        return {};
    case Output::Txt: {
        // One value per input vertex, the source (vertex 0) at distance 0, none negative.
        const std::string text = readFile(out);
        double longest = 0;
        const auto n = vertexCountOf(input, &longest);
        if (!n) return "command accepted an input the reader rejects";
        std::istringstream in(text);
        std::size_t lines = 0;
        for (std::string line; std::getline(in, line); ++lines) {
            char* end = nullptr;
            const double d = std::strtod(line.c_str(), &end);
            if (end == line.c_str() || *end != '\0') return "line " + std::to_string(lines + 1) + " is not a number: " + line;
            if (!(d >= 0)) return "negative or NaN distance on line " + std::to_string(lines + 1);
            if (lines == 0 && !(d <= cmd.sourceTolerance * longest)) return "the source vertex has distance " + line;
        }
        if (lines != *n) return std::to_string(lines) + " values for " + std::to_string(*n) + " vertices";
        if (text.empty() || text.back() != '\n') return "last line unterminated";
        return {};
    }
    case Output::Ply:
        return checkGeometryFile(out);
    case Output::LayoutParam: {
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(stdoutText);
        } catch (const std::exception& e) {
            return std::string("--json output does not parse: ") + e.what();
        }
        if (!j.is_object() || !j.contains("valid")) return "--json printed no 'valid'";
        if (const std::string e = checkGeometryFile(out); !e.empty()) return "layout: " + e;
        const bool valid = j["valid"].get<bool>();
        if (valid != fs::exists(out2))
            return valid ? "valid layout but no --param output" : "--param output for an invalid layout";
        if (!valid) return {};
        if (j.value("param", std::string()) != out2) return "--json names no param output";
        if (const std::string e = checkGeometryFile(out2); !e.empty()) return "param: " + e;
        const std::string text = readFile(out2);
        if (text.rfind("# quadcrust layout", 0) != 0) return "param output without its header line";
        if (text.find("\nvt ") == std::string::npos || text.find("\nf ") == std::string::npos)
            return "param output without vt or f lines";
        if (text.back() != '\n') return "param output: last line unterminated";
        return {};
    }
    case Output::LayoutQuads: {
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(stdoutText);
        } catch (const std::exception& e) {
            return std::string("--json output does not parse: ") + e.what();
        }
        if (!j.is_object() || !j.contains("valid") || !j.contains("quads")) return "--json printed no 'valid' or 'quads'";
        if (const std::string e = checkGeometryFile(out); !e.empty()) return "layout: " + e;
        const bool named = j.contains("quad_mesh");
        if (named != fs::exists(out2))
            return named ? "--json names a quad mesh that is not there" : "quad mesh written but not named in --json";
        if (named && !j["valid"].get<bool>()) return "quad mesh for an invalid layout";
        if (!named) return {};
        if (j["quad_mesh"] != out2) return "--json names another quad mesh: " + j["quad_mesh"].dump();
        if (const std::string e = checkGeometryFile(out2); !e.empty()) return "quads: " + e;
        try {
            const auto q = quadcrust::io::read(out2);
            if (q.faceCount() == 0) return "quad mesh without faces";
            for (std::size_t f = 0; f < q.faceCount(); ++f)
                if (q.faceDegree(f) != 4)
                    return "quad mesh face " + std::to_string(f) + " has " + std::to_string(q.faceDegree(f)) + " corners";
            if (j["quads"] != q.faceCount())
                return "--json reports " + j["quads"].dump() + " quads, the file has " + std::to_string(q.faceCount());
        } catch (const std::exception& e) {
            return std::string("quad mesh does not read back: ") + e.what();
        }
        if (readFile(out2).back() != '\n') return "quad mesh: last line unterminated";
        return {};
    }
    case Output::LayoutPoints: {
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(stdoutText);
        } catch (const std::exception& e) {
            return std::string("--json output does not parse: ") + e.what();
        }
        const std::string domain = j.is_object() ? j.value("domain", std::string()) : std::string();
        if (domain != "points" && domain != "crust")
            return "--domain points gave domain \"" + domain + "\" in --json";
        if (const std::string e = checkGeometryFile(out); !e.empty()) return "layout: " + e;
        return {};
    }
    }
    return "unknown output kind";
}

/// A corpus file on disk and what the reader, called in this process, makes of it.
struct Prepared {
    Case c;
    std::string input;      ///< the file
    bool readerAccepts;     ///< io::read returned a geometry
    bool runThroughCli;     ///< chosen for the CLI runs (see corpusOnDisk)
};

/// Writes the corpus once and reads every file in-process. Every command reads its input with
/// io::read first, so an input the reader rejects takes the same path in every command up to
/// the error; the CLI therefore runs every input the reader accepts (once per distinct
/// geometry: commands see nothing else of the file) and every 15th rejected one. Each CLI run
/// costs a process start (~0.1 s), and this keeps the test near a minute.
const std::vector<Prepared>& corpusOnDisk()
{
    static const std::vector<Prepared> all = [] {
        std::vector<Prepared> out;
        const std::string dir = tempDir() + "/bad_input_corpus";
        fs::create_directories(dir);
        std::vector<std::string> seen;
        std::size_t rejected = 0;
        for (const Case& c : makeCorpus()) {
            Prepared p{c, dir + "/" + c.name + "." + c.ext, false, false};
            {
                std::ofstream f(p.input, std::ios::binary);
                f.write(c.bytes.data(), std::streamsize(c.bytes.size()));
            }
            try {
                const auto g = quadcrust::io::read(p.input);
                p.readerAccepts = true;
                std::string key = quadcrust::voxel::inputHash(g) + (g.normals.empty() ? "" : "+n");
                key += g.fileFaces == 0 ? "points" : "mesh";
                p.runThroughCli = std::find(seen.begin(), seen.end(), key) == seen.end();
                seen.push_back(key);
            } catch (const quadcrust::InputError& e) {
                // The reader's side of the contract: one line, naming the file.
                EXPECT_EQ(e.detail().find('\n'), std::string::npos) << c.name << ": " << e.detail();
                EXPECT_EQ(e.file(), p.input) << c.name;
                p.runThroughCli = rejected++ % 15 == 0;
            } catch (const std::exception& e) {
                ADD_FAILURE() << c.name << ": the reader threw something else than InputError: " << e.what();
                p.runThroughCli = true;
            }
            out.push_back(std::move(p));
        }
        return out;
    }();
    return all;
}

class BadInput : public ::testing::TestWithParam<Command> {};

TEST_P(BadInput, EveryCaseKeepsTheErrorContract)
{
    const Command& cmd = GetParam();
    const std::string root = tempDir() + "/bad_input_" + cmd.name;
    const std::string outDir = root + "/out", capDir = root + "/cap";
    for (const auto& d : {outDir, capDir}) fs::create_directories(d);

    std::size_t runs = 0, accepted = 0, rejected = 0, secondOutputs = 0;
    for (const Prepared& p : corpusOnDisk()) {
        if (cmd.sample.empty() ? !p.runThroughCli
                               : std::find(cmd.sample.begin(), cmd.sample.end(), p.c.name) == cmd.sample.end())
            continue;
        ++runs;
        const Case& c = p.c;
        SCOPED_TRACE(cmd.name + " on " + c.name);
        const std::string& input = p.input;
        const std::string out = cmd.outputName.empty() ? "" : outDir + "/" + cmd.outputName;
        const std::string out2 = cmd.secondOutputName.empty() ? "" : outDir + "/" + cmd.secondOutputName;
        std::vector<std::string> args = {"--quiet", "--threads", "1"};
        for (const auto& a : cmd.args)
            args.push_back(a == "{in}"     ? input
                           : a == "{out}"  ? out
                           : a == "{out2}" ? out2
                           : a == "{png}"  ? decalImage()
                                           : a);

        const auto r = runCliTimed(args, kTimeoutSeconds, capDir);
        const std::string what = cmd.name + " " + c.name + ": " + describe(r.status) + ", stderr: " + r.err;
        EXPECT_TRUE(r.status.exited) << what; // neither a signal nor the time limit
        if (!r.status.exited) {
            for (const auto& name : listDir(outDir)) fs::remove_all(outDir + "/" + name);
            continue;
        }
        const int code = r.status.exitCode;
        EXPECT_TRUE(code == 0 || code == 2 || code == 3) << what;
        // What the reader rejects is an input error in every command; what it accepts, info takes.
        if (!p.readerAccepts) {
            EXPECT_EQ(code, 3) << what;
        }
        if (p.readerAccepts && cmd.name == "info") {
            EXPECT_EQ(code, 0) << what;
        }
        const auto left = listDir(outDir);
        if (code == 0) {
            ++accepted;
            EXPECT_TRUE(r.err.empty()) << what; // --quiet: nothing on stderr when all went well
            const auto expected = expectedOutputs(cmd, r.out);
            EXPECT_EQ(left, expected) << what;
            if (!cmd.secondOutputName.empty())
                secondOutputs += std::count(expected.begin(), expected.end(), cmd.secondOutputName);
            EXPECT_EQ(checkOutput(cmd, out, r.out, input, out2), "") << what;
        } else {
            ++rejected;
            EXPECT_EQ(lineCount(r.err), 1u) << what;
            EXPECT_EQ(r.err.rfind("quadcrust: error: ", 0), 0u) << what;
            if (code == 3) {
                EXPECT_NE(r.err.find(c.name), std::string::npos) << "error names no file: " << what;
            }
            EXPECT_TRUE(r.out.empty()) << what << "; stdout: " << r.out;
            EXPECT_TRUE(left.empty()) << what << "; left in the output folder: " << (left.empty() ? "" : left[0]);
            // Valid files must be accepted (point clouds only by commands that take them).
            const bool pointCloud = c.ext == "xyz" || c.ext == "pcd";
            if (!pointCloud || cmd.takesPointClouds) {
                EXPECT_EQ(c.name.find("_valid"), std::string::npos) << what;
            }
        }
        for (const auto& name : left) fs::remove_all(outDir + "/" + name);
    }
    // Both outcomes occur: the corpus is not all accepted or all rejected by accident.
    if (cmd.sample.empty()) {
        EXPECT_GE(accepted, 5u);
        EXPECT_GE(rejected, 20u);
    } else {
        EXPECT_EQ(runs, cmd.sample.size()) << "a sample case is not in the corpus";
        EXPECT_GE(accepted, 2u);
        EXPECT_GE(rejected, 2u);
    }
    // A row with a second output checked it at least once (the valid inputs give valid layouts).
    if (!cmd.secondOutputName.empty()) {
        EXPECT_GE(secondOutputs, 1u);
    }
    std::printf("[ bad input ] %s: %zu of %zu cases run, %zu accepted, %zu rejected, %zu second outputs checked\n",
                cmd.name.c_str(), runs, corpusOnDisk().size(), accepted, rejected, secondOutputs);
}

INSTANTIATE_TEST_SUITE_P(AllCommands, BadInput, ::testing::ValuesIn(kCommands),
                         [](const ::testing::TestParamInfo<Command>& i) { return i.param.name; });

// The corpus itself covers what it claims: a case per format for each kind of damage.
TEST(BadInputCorpus, CoversEveryFormatAndDamage)
{
    const auto corpus = makeCorpus();
    for (const auto& f : formats()) {
        for (const char* damage : {"_valid", "_truncated_at_", "_nan_coordinate", "_coordinates_1e300",
                                   "_all_points_identical", "_one_point", "_one_triangle", "_collinear_zero_area_faces"}) {
            const std::string key = f.name + damage;
            EXPECT_TRUE(std::any_of(corpus.begin(), corpus.end(), [&](const Case& c) { return c.name.rfind(key, 0) == 0; }))
                << key;
        }
    }
    for (const char* claim : {"off_claims_2147483648", "ply_binary_claims_2147483648", "ply_ascii_claims_2147483648",
                              "pcd_ascii_claims_2147483648", "stl_binary_claims_2147483648"})
        EXPECT_TRUE(std::any_of(corpus.begin(), corpus.end(), [&](const Case& c) { return c.name.rfind(claim, 0) == 0; }))
            << claim;
    // Names are unique: they become file names and appear in the failure messages.
    std::vector<std::string> names;
    for (const auto& c : corpus) names.push_back(c.name);
    std::sort(names.begin(), names.end());
    EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
}

} // namespace
