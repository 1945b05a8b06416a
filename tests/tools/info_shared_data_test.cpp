// SPDX-License-Identifier: MPL-2.0
/// @file info_shared_data_test.cpp
/// @brief `quadcrust info --json` on every shared third-party model must reproduce every count
/// in ../shared/data/stats.jsonl, which an independent script computed with the same definitions.
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;
using quadcrust::test::runCli;
using quadcrust::test::sharedDataDir;

namespace {

std::vector<json> loadStats(const std::string& dir)
{
    std::vector<json> rows;
    std::ifstream in(dir + "/stats.jsonl");
    std::string line;
    while (std::getline(in, line))
        if (!line.empty()) rows.push_back(json::parse(line));
    return rows;
}

bool isModelFile(const fs::path& p)
{
    static const std::set<std::string> exts{".obj", ".off", ".ply", ".stl", ".pcd", ".xyz"};
    std::string e = p.extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return exts.count(e) > 0;
}

} // namespace

TEST(InfoSharedData, EveryModelHasIndependentCounts)
{
    const std::string dir = sharedDataDir();
    if (dir.empty()) return;
    std::set<std::string> listed;
    for (const auto& row : loadStats(dir)) listed.insert(row["file"].get<std::string>());
    std::size_t models = 0;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        if (!entry.is_regular_file() || !isModelFile(entry.path())) continue;
        ++models;
        const std::string rel = fs::relative(entry.path(), dir).generic_string();
        EXPECT_TRUE(listed.count(rel)) << rel << " has no line in stats.jsonl";
    }
    EXPECT_GE(models, 35u) << "the shared data folder looks incomplete";
    EXPECT_EQ(models, listed.size());
}

TEST(InfoSharedData, CountsMatchStatsJsonl)
{
    const std::string dir = sharedDataDir();
    if (dir.empty()) return;
    const auto rows = loadStats(dir);
    ASSERT_FALSE(rows.empty());
    for (const auto& row : rows) {
        const std::string rel = row["file"].get<std::string>();
        SCOPED_TRACE(rel);
        const auto r = runCli({"info", dir + "/" + rel, "--json", "--quiet"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const json got = json::parse(r.out);
        for (const char* key : {"kind", "vertices", "faces", "faces_by_degree", "bbox", "diagonal",
                                "points", "has_normals", "skipped_nan", "seconds", "peak_rss_mb"})
            EXPECT_TRUE(got.contains(key)) << "missing JSON key " << key;

        if (row.contains("PCD")) {
            // PCL-format clouds: the header's POINTS are all accounted for, NaNs skipped.
            const json& h = row["PCD"];
            const std::uint64_t claimed = std::stoull(h["POINTS"].get<std::string>());
            EXPECT_EQ(got["kind"], "points");
            EXPECT_EQ(got["points"].get<std::uint64_t>() + got["skipped_nan"].get<std::uint64_t>(),
                      claimed);
            EXPECT_EQ(got["has_normals"].get<bool>(),
                      h["FIELDS"].get<std::string>().find("normal_x") != std::string::npos);
            if (h["HEIGHT"] != "1") {
                EXPECT_GT(got["skipped_nan"].get<std::uint64_t>(), 0u);
            } else {
                EXPECT_EQ(got["skipped_nan"].get<std::uint64_t>(), 0u);
            }
            continue;
        }
        if (row.contains("points")) {
            EXPECT_EQ(got["kind"], "points");
            EXPECT_EQ(got["points"], row["points"]);
            continue;
        }
        if (row.value("kind", "") == "point set") {
            EXPECT_EQ(got["kind"], "points");
            EXPECT_EQ(got["points"], row["V"]);
            EXPECT_EQ(got["faces"], 0);
            continue;
        }
        EXPECT_NE(got["kind"], "points");
        EXPECT_EQ(got["vertices"], row["V"]);
        EXPECT_EQ(got["faces"], row["F"]);
        EXPECT_EQ(got["faces_by_degree"], row["faces_by_deg"]);
        EXPECT_EQ(got["unreferenced_vertices"], row["unref_v"]);
        EXPECT_EQ(got["duplicate_position_vertices"], row["dup_pos_v"]);
        EXPECT_EQ(got["components"], row["comps"]);
        EXPECT_EQ(got["boundary_edges"], row["bnd_edges"]);
        EXPECT_EQ(got["boundary_loops"], row["bnd_loops"]);
        EXPECT_EQ(got["nonmanifold_edges"], row["nonmanif_edges"]);
        EXPECT_EQ(got["nonmanifold_vertices"], row["nonmanif_verts"]);
        EXPECT_EQ(got["duplicate_faces"], row["dup_faces"]);
        EXPECT_EQ(got["degenerate_faces"], row["degen_faces"]);
        EXPECT_EQ(got["inconsistent_edges"], row["same_dir_halfedges"]);
        EXPECT_EQ(got["euler_characteristic"], row["euler"]);
        if (row.contains("stl_corner_verts")) {
            EXPECT_EQ(got["stl_corners"], row["stl_corner_verts"]);
        }
    }
}
