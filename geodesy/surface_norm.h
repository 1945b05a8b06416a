// SPDX-License-Identifier: MPL-2.0
/// @file surface_norm.h
/// @brief Norms on the tangent planes of a SurfaceMesh (thesis 9.1, 9.3): the general
/// (possibly non-elliptic) interface, the standard norm, and tensor norms built from a tangent
/// vector field with anisotropy γ (the loop metric of 5.1.4) or from the shape operator.
#pragma once

#include "geodesy/surface_mesh.h"
#include "geodesy/vec3.h"

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace quadcrust::geodesy {

/// @brief Symmetric 3×3 tensor {xx, xy, xz, yy, yz, zz} acting on tangent vectors.
using Sym3 = std::array<double, 6>;

/// @brief vᵀ G v.
inline double quadraticForm(const Sym3& g, const Vec3& v)
{
    return g[0] * v[0] * v[0] + g[3] * v[1] * v[1] + g[5] * v[2] * v[2] +
           2.0 * (g[1] * v[0] * v[1] + g[2] * v[0] * v[2] + g[4] * v[1] * v[2]);
}

/// @brief A norm ‖·‖_g sampled per face of a SurfaceMesh; edge and vertex samples are derived.
///
/// The norm need not come from an inner product (thesis 9.3: terrain steepness, HARDI, …),
/// and need not be symmetric: every call gets the vector in its travel direction.
/// Implementations must be positively homogeneous (‖s·v‖ = s‖v‖ for s ≥ 0) and non-negative.
class SurfaceNorm {
public:
    explicit SurfaceNorm(const SurfaceMesh& mesh) : mMesh(&mesh) {}
    virtual ~SurfaceNorm() = default;

    const SurfaceMesh& mesh() const { return *mMesh; }

    /// @brief Length of tangent vector @p v (model units) under the norm of triangle @p f.
    virtual double faceNorm(std::uint32_t f, const Vec3& v) const = 0;
    /// @brief Length of @p v at edge @p e; default: mean of the incident faces' norms.
    virtual double edgeNorm(std::uint32_t e, const Vec3& v) const;
    /// @brief Length of @p v at vertex @p vtx; default: mean of the incident faces' norms.
    virtual double vertexNorm(std::uint32_t vtx, const Vec3& v) const;
    /// @brief For Riemannian norms, the tensor G_e with ‖v‖ = √(vᵀG_e v) at edge @p e; lets the
    /// algorithms skip virtual calls in their inner loops. Default: false (not Riemannian).
    virtual bool edgeTensor(std::uint32_t e, Sym3& out) const;
    /// @brief Upper bound of the local anisotropy γ(x) = max‖v‖/min‖v‖ over unit v (≥ 1).
    virtual double maxAnisotropy() const { return 1.0; }

private:
    const SurfaceMesh* mMesh;
};

/// @brief The standard norm: Euclidean length of the embedded vector.
class StandardNorm final : public SurfaceNorm {
public:
    using SurfaceNorm::SurfaceNorm;
    double faceNorm(std::uint32_t, const Vec3& v) const override { return norm(v); }
    double edgeNorm(std::uint32_t, const Vec3& v) const override { return norm(v); }
    double vertexNorm(std::uint32_t, const Vec3& v) const override { return norm(v); }
    bool edgeTensor(std::uint32_t, Sym3& out) const override;
};

/// @brief Any per-face norm given as a function (general, e.g. non-elliptic norms).
class FunctionNorm final : public SurfaceNorm {
public:
    using Function = std::function<double(std::uint32_t face, const Vec3& v)>;
    /// @param gamma an upper bound of its anisotropy (only used for reporting and step sizes)
    FunctionNorm(const SurfaceMesh& mesh, Function f, double gamma = 1.0)
        : SurfaceNorm(mesh), mF(std::move(f)), mGamma(gamma)
    {}
    double faceNorm(std::uint32_t f, const Vec3& v) const override { return mF(f, v); }
    double maxAnisotropy() const override { return mGamma; }

private:
    Function mF;
    double mGamma;
};

/// @brief Riemannian norm from one tensor per face; edge/vertex tensors are face averages.
class TensorNorm final : public SurfaceNorm {
public:
    /// @param faceTensors one tensor per triangle; must be positive definite on the tangent plane
    /// @param gamma the largest local anisotropy of the tensors (≥ 1)
    /// @throw InputError if the count differs from mesh.faceCount()
    TensorNorm(const SurfaceMesh& mesh, std::vector<Sym3> faceTensors, double gamma);

    double faceNorm(std::uint32_t f, const Vec3& v) const override;
    double edgeNorm(std::uint32_t e, const Vec3& v) const override;
    double vertexNorm(std::uint32_t vtx, const Vec3& v) const override;
    bool edgeTensor(std::uint32_t e, Sym3& out) const override;
    double maxAnisotropy() const override { return mGamma; }

    const Sym3& faceTensor(std::uint32_t f) const { return mFace[f]; }

private:
    std::vector<Sym3> mFace, mEdge, mVertex;
    double mGamma;
};

/// @brief Tensor whose unit ball is stretched along unit tangent @p u of a face with normal @p n:
/// ‖v‖ = √((v·u)² + γ²(v·(n×u))² + (v·n)²), i.e. |v|·√(cos²θ + γ² sin²θ) in the tangent plane
/// (the loop measure c_α of thesis 5.1.4 with α = γ). The normal part keeps γ = 1 exactly standard.
Sym3 fieldAlignedTensor(const Vec3& u, const Vec3& n, double gamma);

/// @brief A direction field per triangle from a constant direction @p dir projected into each
/// face plane (falls back to another axis where @p dir is normal to the face).
std::vector<Vec3> projectedConstantField(const SurfaceMesh& mesh, const Vec3& dir);

/// @brief Averages a per-vertex direction field to the faces, projected into each face plane.
/// Vectors are sign-aligned before averaging, because line fields have no orientation.
/// @throw InputError if the count differs from mesh.vertexCount()
std::vector<Vec3> vertexFieldToFaces(const SurfaceMesh& mesh, const std::vector<Vec3>& vertexField);

/// @brief The loop metric of 5.1.4 from a per-face direction field with anisotropy @p gamma.
/// @throw InputError if @p gamma < 1 or not finite, or the field count differs from faceCount()
TensorNorm directionFieldNorm(const SurfaceMesh& mesh, const std::vector<Vec3>& faceField,
                              double gamma);

/// @brief Principal curvatures of one triangle (estimated from the shape operator).
struct PrincipalCurvature {
    Vec3 minDir{1, 0, 0}; ///< direction of the smaller |κ| (unit, in the face plane)
    Vec3 maxDir{0, 1, 0}; ///< direction of the larger |κ|
    double kMin = 0;      ///< curvature with the smaller magnitude (1/model units)
    double kMax = 0;      ///< curvature with the larger magnitude
};

/// @brief Per-face shape operator fitted to the differences of the vertex normals along the
/// three edges (least squares, after Rusinkiewicz 2004), then eigen-decomposed.
std::vector<PrincipalCurvature> faceCurvatures(const SurfaceMesh& mesh);

/// @brief Curvature tensor norm: cheap along the direction of minimal |κ|, with local anisotropy
/// γ(x) = 1 + (γ − 1)·(|κmax| − |κmin|)/(|κmax| + |κmin|), so umbilic regions (planes, spheres)
/// stay isotropic and strongly curved cylindrical regions reach @p gamma.
/// @throw InputError if @p gamma < 1 or not finite
TensorNorm curvatureNorm(const SurfaceMesh& mesh, double gamma);

} // namespace quadcrust::geodesy
