// SPDX-License-Identifier: MPL-2.0
/// @file write_obj.cpp
/// @brief Wavefront OBJ writer (+ MTL material file), atomic via detail::AtomicFile.
///
/// Numbers are written with std::to_chars' shortest round-trip form: reading the file back gives
/// exactly the same doubles (positions) and floats (normals, texture coordinates), with no more
/// digits than needed. Vertex colours, when the geometry has them, use the common
/// `v x y z r g b` extension (0..1, alpha is not representable) that readObj() reads back.
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/write.h"

#include <charconv>
#include <string>
#include <string_view>

namespace quadcrust::io {
namespace {

/// @brief Text output buffered in memory and handed to the atomic file in large blocks.
class ObjText {
public:
    explicit ObjText(detail::AtomicFile& file) : mFile(file) { mBuf.reserve(kFlush + 256); }

    void put(std::string_view s) { mBuf.append(s); }
    void put(char c) { mBuf.push_back(c); }
    template <typename T>
    void num(T v)
    {
        char tmp[64];
        const auto res = std::to_chars(tmp, tmp + sizeof(tmp), v);
        mBuf.append(tmp, res.ptr);
    }
    /// @brief Ends a line; writes out the buffer once it is large.
    void endLine()
    {
        mBuf.push_back('\n');
        if (mBuf.size() >= kFlush) flush();
    }
    void flush()
    {
        mFile.write(mBuf);
        mBuf.clear();
    }

private:
    static constexpr std::size_t kFlush = 1 << 20;
    detail::AtomicFile& mFile;
    std::string mBuf;
};

/// @brief Rejects names OBJ/MTL cannot hold on their line (they end at a newline).
void checkName(const std::string& path, const char* what, const std::string& name, bool allowSpaces)
{
    for (const char c : name) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f || (!allowSpaces && c == ' '))
            throw InputError(path, std::string(what) + " '" + name + "' contains " +
                                       (c == ' ' ? "a space" : "a control character") +
                                       ", which OBJ/MTL cannot represent");
    }
}

std::string fileName(const std::string& p)
{
    const auto slash = p.find_last_of('/');
    return slash == std::string::npos ? p : p.substr(slash + 1);
}

/// @brief `dir/model.obj` → `dir/model.mtl` (and `dir/model` → `dir/model.mtl`).
std::string mtlPathFor(const std::string& objPath)
{
    const auto slash = objPath.find_last_of('/');
    const auto dot = objPath.find_last_of('.');
    const bool hasExt = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
    return (hasExt ? objPath.substr(0, dot) : objPath) + ".mtl";
}

} // namespace

void writeObj(const std::string& path, const RawGeometry& geom, const ObjWriteOptions& opts)
{
    // === Validate before touching the file system
    const std::size_t nv = geom.vertexCount();
    const bool withTex = !opts.texcoords.empty();
    const bool withNormals = opts.writeNormals && geom.hasNormals();
    const bool withColors = geom.hasColors();
    if (withTex && opts.texcoords.size() != nv)
        throw InputError(path, "write_obj: " + std::to_string(opts.texcoords.size()) +
                                   " texture coordinates for " + std::to_string(nv) + " vertices");
    if (withNormals && geom.normals.size() != nv)
        throw InputError(path, "write_obj: " + std::to_string(geom.normals.size()) + " normals for " +
                                   std::to_string(nv) + " vertices");
    if (withColors && geom.colors.size() != nv)
        throw InputError(path, "write_obj: " + std::to_string(geom.colors.size()) + " colours for " +
                                   std::to_string(nv) + " vertices");
    if (geom.faceOffsets.empty() || geom.faceOffsets.front() != 0 ||
        geom.faceOffsets.back() != geom.faceIndices.size())
        throw InputError(path, "write_obj: face offsets do not match the face index list");
    for (std::size_t c = 0; c < geom.faceIndices.size(); ++c)
        if (geom.faceIndices[c] >= nv)
            throw InputError(path, "write_obj: face corner " + std::to_string(c) + " refers to vertex " +
                                       std::to_string(geom.faceIndices[c]) + " of " + std::to_string(nv));

    const bool withMaterial = !opts.material.empty();
    std::string mtlPath;
    if (withMaterial) {
        checkName(path, "material name", opts.material, false);
        checkName(path, "texture image", opts.textureImage, true);
        mtlPath = mtlPathFor(path);
        if (mtlPath == path) throw InputError(path, "write_obj: the OBJ path ends in .mtl");
    }

    // === OBJ
    detail::AtomicFile objFile(path);
    ObjText out(objFile);
    out.put("# written by quadcrust");
    out.endLine();
    if (withMaterial) {
        out.put("mtllib ");
        out.put(fileName(mtlPath));
        out.endLine();
    }
    for (std::size_t i = 0; i < nv; ++i) {
        const auto& p = geom.positions[i];
        out.put("v ");
        out.num(p[0]);
        out.put(' ');
        out.num(p[1]);
        out.put(' ');
        out.num(p[2]);
        if (withColors) {
            for (int k = 0; k < 3; ++k) {
                out.put(' ');
                out.num(geom.colors[i][k] / 255.0);
            }
        }
        out.endLine();
    }
    if (withTex) {
        for (const auto& t : opts.texcoords) {
            out.put("vt ");
            out.num(t[0]);
            out.put(' ');
            out.num(t[1]);
            out.endLine();
        }
    }
    if (withNormals) {
        for (const auto& n : geom.normals) {
            out.put("vn ");
            out.num(n[0]);
            out.put(' ');
            out.num(n[1]);
            out.put(' ');
            out.num(n[2]);
            out.endLine();
        }
    }
    if (withMaterial) {
        out.put("usemtl ");
        out.put(opts.material);
        out.endLine();
    }
    // vt and vn are indexed like the vertices, so every corner repeats its vertex index.
    for (std::size_t f = 0; f < geom.faceCount(); ++f) {
        out.put('f');
        const std::uint32_t* c = geom.faceBegin(f);
        for (std::uint32_t k = 0, n = geom.faceDegree(f); k < n; ++k) {
            const std::uint64_t i = std::uint64_t(c[k]) + 1;
            out.put(' ');
            out.num(i);
            if (withTex || withNormals) {
                out.put('/');
                if (withTex) out.num(i);
                if (withNormals) {
                    out.put('/');
                    out.num(i);
                }
            }
        }
        out.endLine();
    }
    out.flush();

    // === MTL (committed first: an OBJ naming a missing mtllib is worse than a stray MTL)
    if (withMaterial) {
        detail::AtomicFile mtlFile(mtlPath);
        std::string mtl = "# written by quadcrust\nnewmtl " + opts.material + "\n";
        // With a texture, Kd is white: viewers multiply the texture by Kd.
        mtl += "Ka 0.2 0.2 0.2\n";
        mtl += opts.textureImage.empty() ? "Kd 0.8 0.8 0.8\n" : "Kd 1 1 1\n";
        mtl += "Ks 0 0 0\nNs 1\nd 1\nillum 1\n";
        if (!opts.textureImage.empty()) mtl += "map_Kd " + opts.textureImage + "\n";
        mtlFile.write(mtl);
        mtlFile.commit();
    }
    objFile.commit();
}

void writePolylineObj(const std::string& path, const std::vector<std::array<double, 3>>& points,
                      const std::string& comment)
{
    detail::AtomicFile file(path);
    ObjText out(file);
    if (!comment.empty()) {
        out.put("# ");
        out.put(comment);
        out.endLine();
    }
    for (const auto& p : points) {
        out.put("v ");
        for (int c = 0; c < 3; ++c) {
            out.num(p[c]);
            if (c < 2) out.put(' ');
        }
        out.endLine();
    }
    if (points.size() >= 2) {
        out.put('l');
        for (std::size_t i = 1; i <= points.size(); ++i) {
            out.put(' ');
            out.num(i);
        }
        out.endLine();
    }
    out.flush();
    file.commit();
}

} // namespace quadcrust::io
