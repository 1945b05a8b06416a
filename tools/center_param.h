// SPDX-License-Identifier: MPL-2.0
/// @file center_param.h
/// @brief The center-point options `param` and `decal` share (--center, --up, --tangent,
/// --normal, --size, --rotate and the crust options) and the one place that turns them into a
/// parameterisation with its distortion and JSON keys. Implemented in cmd_param.cpp.
#pragma once

#include "geodesy/parameterization.h"
#include "tools/crust_options.h"

#include <array>
#include <string>

namespace CLI {
class App;
}
namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::tools {

class Context;

/// @brief Values of the center-point options (text as given; checked by checkCenterArgs()).
struct CenterArgs {
    std::string center;  ///< X,Y,Z
    std::string up;      ///< X,Y,Z or empty
    std::string tangent; ///< X,Y,Z or empty
    std::string normal;  ///< X,Y,Z or empty
    std::string size;    ///< S or S% of the bounding-box diagonal; empty = 20%
    double rotate = 0;   ///< degrees
    CrustArgs crust;
};

/// @brief Registers the center-point and crust options on @p cmd.
void addCenterOptions(CLI::App* cmd, CenterArgs& args);

/// @brief Usage checks at parse time.
/// @throw CLI::ValidationError for a malformed point or size, or both --up and --tangent.
void checkCenterArgs(const CenterArgs& args);

/// @brief A computed center-point parameterisation.
struct CenterResult {
    geodesy::VertexParam param;
    geodesy::ParamDistortion distortion;
    double size = 0; ///< decal side, model units
};

/// @brief Builds the crust, solves the polar map and measures the distortion (phases "crust",
/// "param", "distortion"); adds the JSON keys covered_vertices, reached_vertices,
/// angle_distortion, area_distortion, distortion_elements, distortion_from, size, rotate,
/// center, normal, u_axis, v_axis and the crust keys.
/// @throw InputError for a centre out of reach; CLI::ValidationError (usage) for an up/tangent
/// direction parallel to the normal.
CenterResult runCenterParam(Context& ctx, const io::RawGeometry& geom, const CenterArgs& args);

/// @brief Preview view (azimuth, elevation in degrees) looking at @p r's centre along its normal.
std::array<double, 2> viewFacing(const CenterResult& r);

/// @brief Lower-case extension of @p path without the dot ("" if none).
std::string lowerExtensionOf(const std::string& path);

} // namespace quadcrust::tools
