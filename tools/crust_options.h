// SPDX-License-Identifier: MPL-2.0
/// @file crust_options.h
/// @brief The crust options every crust-based command takes (CLI.md "Crust options") and the
/// one place that turns them into a crust with its node graph and node normals.
#pragma once

#include "voxel/crust.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}
namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::tools {

class Context;

/// @brief Values of the crust options.
struct CrustArgs {
    std::int64_t resolution = 256;
    double voxelSize = 0;
    std::string closeGaps;  ///< W, W% or auto; empty = auto for point clouds, none otherwise
    std::int64_t tileSize = 0;
    std::string crustFile;  ///< --crust CRUST.vdb
};

/// @brief Registers --resolution, --voxel-size, --close-gaps, --tile-size and --crust on @p cmd.
void addCrustOptions(CLI::App* cmd, CrustArgs& args);

/// @brief Gap width in model units for `--close-gaps` @p spec (`W`, `W%`, `auto`, or empty =
/// the default: auto for point clouds, none otherwise).
/// @throw CLI::ValidationError for a malformed width.
double gapWidth(const std::string& spec, const io::RawGeometry& geom);

/// @brief A crust ready for geodesics: cells, node graph and node normals.
struct PreparedCrust {
    voxel::Crust crust;
    std::unique_ptr<voxel::NodeComplex> nodes;
    voxel::NodeNormals normals;
    std::int64_t resolution = 0;
    double voxelSize = 0;
    double closeGaps = 0;
    int gamma = 0;
    bool fromFile = false;
};

/// @brief Builds the crust of @p geom from @p args (or reads --crust and checks it belongs to
/// @p geom), then its nodes and normals; timed as phase "crust", progress on ctx. Adds the JSON
/// keys resolution, voxel_size, close_gaps, gamma, solid_cells, bridge_cells, nodes.
/// @throw InputError as voxel::voxelize() and voxel::readCrustVdb().
PreparedCrust prepareCrust(Context& ctx, const io::RawGeometry& geom, const CrustArgs& args);

/// @brief Parses a point `X,Y,Z` given to @p option.
/// @throw CLI::ValidationError (usage error) if it is not three finite numbers.
std::array<double, 3> parsePoint(const std::string& text, const std::string& option);

/// @brief Writes one value per input vertex / point to @p output by its extension: .txt (one
/// per line, inf where unreached), .csv (x,y,z,@p name) or .ply (the input with a float vertex
/// property @p name). Atomic.
void writeVertexValues(const std::string& output, const io::RawGeometry& geom, const std::string& name,
                       const std::vector<double>& values);

} // namespace quadcrust::tools
