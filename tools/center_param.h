// SPDX-License-Identifier: MPL-2.0
/// @file center_param.h
/// @brief The local-parameterisation options `param` and `decal` share — center point
/// (--center, --up, --tangent, --normal, --size, --rotate), corner points (--corners), boundary
/// curves (--curves) and the crust options — and the one place that turns them into a
/// parameterisation with its distortion and JSON keys (thesis 10.4). Implemented in
/// cmd_param.cpp.
#pragma once

#include "geodesy/parameterization.h"
#include "tools/crust_options.h"

#include <array>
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

/// @brief Values of the local-parameterisation options (text as given; checked by
/// checkLocalParamArgs()). Exactly one of center, corners and curves is set.
struct LocalParamArgs {
    std::string center;  ///< X,Y,Z
    std::string up;      ///< X,Y,Z or empty
    std::string tangent; ///< X,Y,Z or empty
    std::string normal;  ///< X,Y,Z or empty
    std::string size;    ///< S or S% of the bounding-box diagonal; empty = 20%
    double rotate = 0;   ///< degrees
    std::string corners; ///< X,Y,Z;X,Y,Z;X,Y,Z;X,Y,Z (image corners (0,0), (1,0), (1,1), (0,1))
    std::string curves;  ///< OBJ with four `l` polylines u0, v0, u1, v1
    CrustArgs crust;
};

/// @brief The --curves file format, for help texts and README.
extern const char* const kCurvesFormatHelp;

/// @brief Registers the local-parameterisation and crust options on @p cmd.
void addLocalParamOptions(CLI::App* cmd, LocalParamArgs& args);

/// @brief Usage checks at parse time.
/// @throw CLI::ValidationError for not exactly one of --center / --corners / --curves, a
/// malformed point, size or corner list, center-point options with corners or curves, or both
/// --up and --tangent.
void checkLocalParamArgs(const LocalParamArgs& args);

/// @brief A computed local parameterisation.
struct LocalParamResult {
    std::string mode; ///< "center", "corners" or "curves"
    geodesy::VertexParam param;
    geodesy::ParamDistortion distortion;
    double size = 0; ///< center: decal side, model units; 0 otherwise
    /// corners / curves: the quadrilateral's curves u0, v0, u1, v1 and corners P0..P3.
    std::array<std::vector<geodesy::Vec3>, 4> curves;
    std::vector<geodesy::Vec3> corners;
};

/// @brief Builds the crust, computes the parameterisation the options ask for and measures its
/// distortion (phases "crust", "param", "distortion"); adds the JSON keys mode,
/// covered_vertices, reached_vertices, vertices, angle_distortion, area_distortion,
/// distortion_elements, distortion_from, center, normal, u_axis, v_axis and the crust keys;
/// center: size, rotate; corners / curves: corners, side_lengths, bridged, inside_nodes.
/// @throw InputError for a centre or corners out of reach, corners that span no quadrilateral,
/// a bad --curves file; CLI::ValidationError (usage) for an up/tangent direction parallel to
/// the normal.
LocalParamResult runLocalParam(Context& ctx, const io::RawGeometry& geom, const LocalParamArgs& args);

/// @brief Preview view (azimuth, elevation in degrees) looking at @p r's centre along its normal.
std::array<double, 2> viewFacing(const LocalParamResult& r);

} // namespace quadcrust::tools
