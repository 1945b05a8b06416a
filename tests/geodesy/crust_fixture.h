// SPDX-License-Identifier: MPL-2.0
/// @file crust_fixture.h
/// @brief The crust of a test model with its nodes, node normals and distance solver, as the
/// crust geodesy tests (distances, paths, parameterisations) all need it.
#pragma once

#include "geodesy/crust_distance.h"
#include "io/raw_geometry.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <memory>

namespace quadcrust::test {

/// @brief voxelize() at @p resolution with gap width @p closeGaps, then nodes, normals and a
/// solver with @p opts. Keeps @p g by reference through the solver: it must outlive the fixture.
struct CrustFixture {
    voxel::VoxelizeResult vox;
    std::unique_ptr<voxel::NodeComplex> nodes;
    voxel::NodeNormals normals;
    std::unique_ptr<geodesy::CrustDistanceSolver> solver;

    CrustFixture(const io::RawGeometry& g, int resolution, double closeGaps = 0,
                 const geodesy::CrustDistanceOptions& opts = {})
    {
        voxel::VoxelizeOptions vo;
        vo.resolution = resolution;
        vo.closeGaps = closeGaps;
        vox = voxel::voxelize(g, vo);
        nodes = std::make_unique<voxel::NodeComplex>(vox.crust);
        normals = voxel::computeNodeNormals(g, vox.crust, *nodes);
        solver = std::make_unique<geodesy::CrustDistanceSolver>(g, vox.crust, *nodes, &normals, opts);
    }
    /// @brief λ, model units.
    double voxelSize() const { return vox.voxelSize; }
};

} // namespace quadcrust::test
