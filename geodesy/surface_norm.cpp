// SPDX-License-Identifier: MPL-2.0
/// @file surface_norm.cpp
/// @brief Tensor and general norms on SurfaceMesh (thesis 9.3); shape operator after
/// S. Rusinkiewicz, "Estimating curvatures and their derivatives on triangle meshes", 3DPVT 2004.
#include "geodesy/surface_norm.h"

#include "io/errors.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <string>

namespace quadcrust::geodesy {

namespace {

void checkGamma(double gamma)
{
    if (!(gamma >= 1.0) || !std::isfinite(gamma))
        throw InputError("", "anisotropy gamma must be a finite number >= 1, got " +
                                 std::to_string(gamma));
}

Sym3 outer(const Vec3& a, double w)
{
    return {w * a[0] * a[0], w * a[0] * a[1], w * a[0] * a[2],
            w * a[1] * a[1], w * a[1] * a[2], w * a[2] * a[2]};
}

void addTo(Sym3& acc, const Sym3& g, double w = 1.0)
{
    for (int i = 0; i < 6; ++i) acc[i] += w * g[i];
}

/// Unit vector in the plane of @p n closest to @p d; another axis if @p d is (nearly) normal.
Vec3 projectToPlane(const Vec3& d, const Vec3& n)
{
    Vec3 p = d - dot(d, n) * n;
    if (norm(p) < 1e-9 * std::max(norm(d), 1e-300)) {
        for (const Vec3 axis : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
            p = axis - dot(axis, n) * n;
            if (norm(p) > 0.1) break;
        }
    }
    return normalized(p);
}

} // namespace

// === SurfaceNorm defaults

namespace {

/// @brief Mean of @p sn's face norms of @p v over the incidence range [@p begin, @p end),
/// whose i-th face is @p face(i); the plain Euclidean norm where the range is empty.
template <class FaceAt>
double meanFaceNorm(const SurfaceNorm& sn, std::uint32_t begin, std::uint32_t end, FaceAt face, const Vec3& v)
{
    if (begin == end) return norm(v);
    double sum = 0;
    for (std::uint32_t i = begin; i < end; ++i) sum += sn.faceNorm(face(i), v);
    return sum / static_cast<double>(end - begin);
}

/// @brief Mean of @p faceTensors over the incidence range [@p begin, @p end), whose i-th face is
/// @p face(i); the identity where the range is empty.
template <class FaceAt>
Sym3 meanFaceTensor(const std::vector<Sym3>& faceTensors, std::uint32_t begin, std::uint32_t end, FaceAt face)
{
    if (begin == end) return Sym3{1, 0, 0, 1, 0, 1};
    Sym3 acc{};
    for (std::uint32_t i = begin; i < end; ++i) addTo(acc, faceTensors[face(i)]);
    for (int j = 0; j < 6; ++j) acc[j] /= static_cast<double>(end - begin);
    return acc;
}

} // namespace

double SurfaceNorm::edgeNorm(std::uint32_t e, const Vec3& v) const
{
    return meanFaceNorm(*this, mMesh->edgeFaceBegin(e), mMesh->edgeFaceEnd(e),
                        [&](std::uint32_t i) { return mMesh->edgeFace(i); }, v);
}

double SurfaceNorm::vertexNorm(std::uint32_t vtx, const Vec3& v) const
{
    return meanFaceNorm(*this, mMesh->vertexFaceBegin(vtx), mMesh->vertexFaceEnd(vtx),
                        [&](std::uint32_t i) { return mMesh->vertexFace(i); }, v);
}

bool SurfaceNorm::edgeTensor(std::uint32_t, Sym3&) const { return false; }

bool StandardNorm::edgeTensor(std::uint32_t, Sym3& out) const
{
    out = {1, 0, 0, 1, 0, 1};
    return true;
}

// === TensorNorm

TensorNorm::TensorNorm(const SurfaceMesh& mesh, std::vector<Sym3> faceTensors, double gamma)
    : SurfaceNorm(mesh), mFace(std::move(faceTensors)), mGamma(gamma)
{
    if (mFace.size() != mesh.faceCount())
        throw InputError("", "tensor norm: " + std::to_string(mFace.size()) +
                                 " tensors for " + std::to_string(mesh.faceCount()) + " faces");
    checkGamma(gamma);
    mEdge.resize(mesh.edgeCount());
    for (std::uint32_t e = 0; e < mesh.edgeCount(); ++e)
        mEdge[e] = meanFaceTensor(mFace, mesh.edgeFaceBegin(e), mesh.edgeFaceEnd(e),
                                  [&](std::uint32_t i) { return mesh.edgeFace(i); });
    mVertex.resize(mesh.vertexCount());
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v)
        mVertex[v] = meanFaceTensor(mFace, mesh.vertexFaceBegin(v), mesh.vertexFaceEnd(v),
                                    [&](std::uint32_t i) { return mesh.vertexFace(i); });
}

double TensorNorm::faceNorm(std::uint32_t f, const Vec3& v) const
{
    return std::sqrt(std::max(0.0, quadraticForm(mFace[f], v)));
}

double TensorNorm::edgeNorm(std::uint32_t e, const Vec3& v) const
{
    return std::sqrt(std::max(0.0, quadraticForm(mEdge[e], v)));
}

double TensorNorm::vertexNorm(std::uint32_t vtx, const Vec3& v) const
{
    return std::sqrt(std::max(0.0, quadraticForm(mVertex[vtx], v)));
}

bool TensorNorm::edgeTensor(std::uint32_t e, Sym3& out) const
{
    out = mEdge[e];
    return true;
}

// === Field-aligned tensors

Sym3 fieldAlignedTensor(const Vec3& u, const Vec3& n, double gamma)
{
    const Vec3 b = cross(n, u);
    Sym3 g = outer(u, 1.0);
    addTo(g, outer(b, gamma * gamma));
    addTo(g, outer(n, 1.0));
    return g;
}

std::vector<Vec3> projectedConstantField(const SurfaceMesh& mesh, const Vec3& dir)
{
    std::vector<Vec3> out(mesh.faceCount());
    for (std::uint32_t f = 0; f < mesh.faceCount(); ++f) out[f] = projectToPlane(dir, mesh.faceNormal(f));
    return out;
}

std::vector<Vec3> vertexFieldToFaces(const SurfaceMesh& mesh, const std::vector<Vec3>& vertexField)
{
    if (vertexField.size() != mesh.vertexCount())
        throw InputError("", "direction field: " + std::to_string(vertexField.size()) +
                                 " vectors for " + std::to_string(mesh.vertexCount()) + " vertices");
    std::vector<Vec3> out(mesh.faceCount());
    for (std::uint32_t f = 0; f < mesh.faceCount(); ++f) {
        const Vec3& n = mesh.faceNormal(f);
        Vec3 ref{0, 0, 0}, acc{0, 0, 0};
        for (std::uint32_t c : mesh.triangle(f)) {
            Vec3 d = vertexField[c] - dot(vertexField[c], n) * n;
            if (norm(ref) == 0) ref = d;
            if (dot(d, ref) < 0) d = -1.0 * d;
            acc = acc + d;
        }
        out[f] = projectToPlane(norm(acc) > 0 ? acc : Vec3{1, 0, 0}, n);
    }
    return out;
}

TensorNorm directionFieldNorm(const SurfaceMesh& mesh, const std::vector<Vec3>& faceField,
                              double gamma)
{
    checkGamma(gamma);
    if (faceField.size() != mesh.faceCount())
        throw InputError("", "direction field: " + std::to_string(faceField.size()) +
                                 " vectors for " + std::to_string(mesh.faceCount()) + " faces");
    std::vector<Sym3> g(mesh.faceCount());
    for (std::uint32_t f = 0; f < mesh.faceCount(); ++f) {
        const Vec3& n = mesh.faceNormal(f);
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(faceField[f][c]))
                throw InputError("", "direction field: vector " + std::to_string(f) +
                                         " is not finite");
        if (norm(n) == 0) { // degenerate triangle: no tangent plane, keep it isotropic
            g[f] = {1, 0, 0, 1, 0, 1};
            continue;
        }
        g[f] = fieldAlignedTensor(projectToPlane(faceField[f], n), n, gamma);
    }
    return TensorNorm(mesh, std::move(g), gamma);
}

// === Curvature

std::vector<PrincipalCurvature> faceCurvatures(const SurfaceMesh& mesh)
{
    std::vector<PrincipalCurvature> out(mesh.faceCount());
    for (std::uint32_t f = 0; f < mesh.faceCount(); ++f) {
        const Vec3& n = mesh.faceNormal(f);
        if (norm(n) == 0) continue;
        const auto& t = mesh.triangle(f);
        const Vec3 tu = normalized(mesh.position(t[1]) - mesh.position(t[0]));
        const Vec3 tv = cross(n, tu);
        // Rows: S·(e·tu, e·tv) = (Δn·tu, Δn·tv) for the three edges; unknowns (a, b, c) of
        // the symmetric 2×2 shape operator [[a, b], [b, c]].
        Eigen::Matrix<double, 6, 3> A;
        Eigen::Matrix<double, 6, 1> rhs;
        for (int i = 0; i < 3; ++i) {
            const Vec3 e = mesh.position(t[(i + 2) % 3]) - mesh.position(t[(i + 1) % 3]);
            const Vec3 dn = mesh.vertexNormal(t[(i + 2) % 3]) - mesh.vertexNormal(t[(i + 1) % 3]);
            const double eu = dot(e, tu), ev = dot(e, tv);
            A.row(2 * i) << eu, ev, 0;
            A.row(2 * i + 1) << 0, eu, ev;
            rhs(2 * i) = dot(dn, tu);
            rhs(2 * i + 1) = dot(dn, tv);
        }
        const Eigen::Vector3d abc = A.colPivHouseholderQr().solve(rhs);
        if (!abc.allFinite()) continue;
        Eigen::Matrix2d S;
        S << abc(0), abc(1), abc(1), abc(2);
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
        const Eigen::Vector2d k = es.eigenvalues();
        const Eigen::Matrix2d V = es.eigenvectors();
        const int iMin = std::abs(k(0)) <= std::abs(k(1)) ? 0 : 1, iMax = 1 - iMin;
        PrincipalCurvature& pc = out[f];
        pc.kMin = k(iMin);
        pc.kMax = k(iMax);
        pc.minDir = normalized(V(0, iMin) * tu + V(1, iMin) * tv);
        pc.maxDir = normalized(V(0, iMax) * tu + V(1, iMax) * tv);
    }
    return out;
}

TensorNorm curvatureNorm(const SurfaceMesh& mesh, double gamma)
{
    checkGamma(gamma);
    const auto pcs = faceCurvatures(mesh);
    std::vector<Sym3> g(mesh.faceCount());
    for (std::uint32_t f = 0; f < mesh.faceCount(); ++f) {
        const Vec3& n = mesh.faceNormal(f);
        if (norm(n) == 0) {
            g[f] = {1, 0, 0, 1, 0, 1};
            continue;
        }
        const double a = std::abs(pcs[f].kMax), b = std::abs(pcs[f].kMin);
        const double ratio = a + b > 0 ? (a - b) / (a + b) : 0.0;
        g[f] = fieldAlignedTensor(pcs[f].minDir, n, 1.0 + (gamma - 1.0) * ratio);
    }
    return TensorNorm(mesh, std::move(g), gamma);
}

} // namespace quadcrust::geodesy
