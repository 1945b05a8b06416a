// SPDX-License-Identifier: MPL-2.0
/// @file triangle_mesh_domain.cpp
/// @brief TriangleMeshDomain: OpenMesh connectivity, per-face frames, dual-edge transport
/// angles (Levi-Civita connection of the unfolded mesh, [CDS10]) and vertex-ring cells.
#include "layout/triangle_mesh_domain.h"

#include "io/errors.h"
#include "layout/detail/vec.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace quadcrust::layout {

namespace {

using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;

/// Silences OpenMesh's own stderr complaints while faces are added: the domain reports the
/// problem itself, as one InputError line.
class QuietOpenMesh {
public:
    QuietOpenMesh() : mWasEnabled(::omerr().is_enabled()) { ::omerr().disable(); }
    ~QuietOpenMesh()
    {
        if (mWasEnabled) ::omerr().enable();
    }

private:
    bool mWasEnabled;
};

} // namespace

struct TriangleMeshDomain::Impl {
    Mesh mesh; // connectivity only; positions live in `pos`
    std::vector<Vec3> pos;
    std::vector<TangentFrame> frames;
    std::vector<double> areas;
    std::vector<std::uint32_t> sampleFace;
    std::vector<std::array<std::uint32_t, 3>> corners; // cell ids per sample
    std::vector<std::uint32_t> boundaryEdgeOf;         // per sample: longest boundary edge id or kNoIndex
    std::vector<DomainLink> links;
    std::vector<std::uint32_t> linkOffsets, linkIds;   // CSR sample -> links
    std::vector<DomainCell> cells;
    std::vector<std::uint32_t> cellVertex;  // cell -> input vertex
    std::vector<std::uint32_t> vertexCell;  // input vertex -> cell (kNoIndex if unused)
    long euler = 0;
    std::size_t boundaryLoops = 0;
};

TriangleMeshDomain::~TriangleMeshDomain() = default;

TriangleMeshDomain::TriangleMeshDomain(const io::RawGeometry& g) : mImpl(std::make_unique<Impl>())
{
    Impl& m = *mImpl;
    const std::string& file = g.sourcePath;
    if (g.faceCount() == 0) throw InputError(file, "triangle-mesh domain: the input has no faces");
    const std::size_t nv = g.vertexCount();

    // === Used vertices become cells, in input order.
    m.vertexCell.assign(nv, kNoIndex);
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* c = g.faceBegin(f);
        const std::uint32_t n = g.faceDegree(f);
        if (n < 3)
            throw InputError(file, "triangle-mesh domain: face " + std::to_string(f) + " has " +
                                       std::to_string(n) + " corners");
        for (std::uint32_t k = 0; k < n; ++k) {
            if (c[k] >= nv)
                throw InputError(file, "triangle-mesh domain: face " + std::to_string(f) +
                                           " uses vertex " + std::to_string(c[k]) +
                                           " out of range [0, " + std::to_string(nv) + ")");
            for (std::uint32_t j = 0; j < k; ++j)
                if (c[j] == c[k])
                    throw InputError(file, "triangle-mesh domain: face " + std::to_string(f) +
                                               " repeats vertex " + std::to_string(c[k]));
            m.vertexCell[c[k]] = 0;
        }
    }
    for (std::size_t v = 0; v < nv; ++v) {
        if (m.vertexCell[v] == kNoIndex) continue;
        const auto& p = g.positions[v];
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            throw InputError(file, "triangle-mesh domain: vertex " + std::to_string(v) +
                                       " has a non-finite coordinate");
        m.vertexCell[v] = std::uint32_t(m.cellVertex.size());
        m.cellVertex.push_back(std::uint32_t(v));
        m.pos.push_back(p);
    }
    {
        // Curvature and field solves use products of up to four lengths; beyond this range they
        // overflow or underflow and the field comes out wrong or non-finite.
        double longest = 0, largest = 0;
        for (int a = 0; a < 3; ++a) {
            double lo = 0, hi = 0;
            for (std::size_t i = 0; i < m.pos.size(); ++i) {
                lo = i ? std::min(lo, m.pos[i][a]) : m.pos[i][a];
                hi = i ? std::max(hi, m.pos[i][a]) : m.pos[i][a];
                largest = std::max(largest, std::abs(m.pos[i][a]));
            }
            longest = std::max(longest, hi - lo);
        }
        if (largest > 1e30 || (longest > 0 && longest < 1e-30)) {
            char msg[160];
            std::snprintf(msg, sizeof msg, "triangle-mesh domain: model size %.3g, largest coordinate %.3g: "
                          "outside [1e-30, 1e30] model units; rescale the model", longest, largest);
            throw InputError(file, msg);
        }
    }

    // === Connectivity (OpenMesh refuses non-manifold and inconsistently oriented faces).
    {
        QuietOpenMesh quiet;
        m.mesh.reserve(m.pos.size(), g.faceIndices.size(), g.faceIndices.size());
        for (std::size_t i = 0; i < m.pos.size(); ++i) m.mesh.add_vertex(Mesh::Point(0, 0, 0));
        for (std::size_t f = 0; f < g.faceCount(); ++f) {
            const std::uint32_t* c = g.faceBegin(f);
            const std::uint32_t n = g.faceDegree(f);
            for (std::uint32_t k = 1; k + 1 < n; ++k) {
                const Mesh::VertexHandle vh[3] = {Mesh::VertexHandle(int(m.vertexCell[c[0]])),
                                                  Mesh::VertexHandle(int(m.vertexCell[c[k]])),
                                                  Mesh::VertexHandle(int(m.vertexCell[c[k + 1]]))};
                const auto fh = m.mesh.add_face(vh[0], vh[1], vh[2]);
                if (!fh.is_valid())
                    throw InputError(file, "triangle-mesh domain: face " + std::to_string(f) +
                                               " makes the mesh non-manifold or flips its "
                                               "orientation (use the point-based domain)");
                m.sampleFace.push_back(std::uint32_t(f));
            }
        }
    }
    const Mesh& mesh = m.mesh;
    const std::size_t nf = mesh.n_faces();
    // OpenMesh accepts a vertex where several fans touch (on the boundary); its ring would then
    // cover only one fan and the index sums would no longer add up to χ.
    for (const auto vh : mesh.vertices())
        if (!mesh.is_manifold(vh))
            throw InputError(file, "triangle-mesh domain: vertex " + std::to_string(m.cellVertex[vh.idx()]) +
                                       " is non-manifold (its faces form more than one fan; use the "
                                       "point-based domain)");

    // === Per-face frames and areas.
    m.frames.resize(nf);
    m.areas.resize(nf);
    m.corners.resize(nf);
    m.boundaryEdgeOf.assign(nf, kNoIndex);
    for (std::size_t f = 0; f < nf; ++f) {
        const auto fh = Mesh::FaceHandle(int(f));
        auto h = mesh.halfedge_handle(fh);
        std::array<std::uint32_t, 3> v{};
        for (int k = 0; k < 3; ++k) {
            v[k] = std::uint32_t(mesh.from_vertex_handle(h).idx());
            h = mesh.next_halfedge_handle(h);
        }
        m.corners[f] = v;
        const Vec3 &p0 = m.pos[v[0]], &p1 = m.pos[v[1]], &p2 = m.pos[v[2]];
        const Vec3 c = detail::cross(detail::sub(p1, p0), detail::sub(p2, p0));
        const double cn = detail::norm(c);
        m.areas[f] = 0.5 * cn;
        TangentFrame& fr = m.frames[f];
        fr.origin = detail::scale(detail::add(detail::add(p0, p1), p2), 1.0 / 3);
        // A zero-area triangle has no plane of its own; any frame keeps the stages finite.
        fr.normal = cn > 0 ? detail::scale(c, 1 / cn) : Vec3{0, 0, 1};
        Vec3 e1 = detail::sub(p1, p0);
        e1 = detail::sub(e1, detail::scale(fr.normal, detail::dot(e1, fr.normal)));
        if (detail::norm(e1) <= 1e-300)
            e1 = std::abs(fr.normal[0]) < 0.9 ? detail::cross(fr.normal, Vec3{1, 0, 0})
                                              : detail::cross(fr.normal, Vec3{0, 1, 0});
        fr.e1 = detail::normalized(e1);
        fr.e2 = detail::cross(fr.normal, fr.e1);
    }

    // === Links across interior edges, with transport angles.
    std::vector<std::uint32_t> edgeLink(mesh.n_edges(), kNoIndex);
    std::vector<double> boundaryLen(nf, -1.0);
    for (const auto eh : mesh.edges()) {
        const auto h0 = mesh.halfedge_handle(eh, 0), h1 = mesh.halfedge_handle(eh, 1);
        const auto u = std::uint32_t(mesh.from_vertex_handle(h0).idx());
        const auto w = std::uint32_t(mesh.to_vertex_handle(h0).idx());
        const Vec3 t = detail::sub(m.pos[w], m.pos[u]);
        if (mesh.is_boundary(eh)) {
            const auto h = mesh.is_boundary(h0) ? h1 : h0;
            const auto f = std::uint32_t(mesh.face_handle(h).idx());
            // Several boundary edges (a corner triangle): the longest one sets the tangent.
            if (detail::norm(t) > boundaryLen[f]) {
                boundaryLen[f] = detail::norm(t);
                m.boundaryEdgeOf[f] = std::uint32_t(eh.idx());
            }
            continue;
        }
        DomainLink l;
        l.a = std::uint32_t(mesh.face_handle(h0).idx());
        l.b = std::uint32_t(mesh.face_handle(h1).idx());
        // Unfolding across the edge is a rotation about it, so it keeps the edge direction:
        // the transport angle is the difference of the edge's angles in the two frames.
        l.transport = wrapAngle(angleInFrame(m.frames[l.b], t) - angleInFrame(m.frames[l.a], t));
        l.length = detail::norm(detail::sub(m.frames[l.a].origin, m.frames[l.b].origin));
        l.width = detail::norm(t);
        // Clockwise around u the ring crosses h0 from its left face (a) to its right face (b).
        l.cells = {u, w};
        edgeLink[eh.idx()] = std::uint32_t(m.links.size());
        m.links.push_back(l);
    }
    m.linkOffsets.assign(nf + 1, 0);
    for (const auto& l : m.links) {
        ++m.linkOffsets[l.a + 1];
        ++m.linkOffsets[l.b + 1];
    }
    for (std::size_t f = 0; f < nf; ++f) m.linkOffsets[f + 1] += m.linkOffsets[f];
    m.linkIds.resize(m.linkOffsets[nf]);
    {
        std::vector<std::uint32_t> fill(m.linkOffsets.begin(), m.linkOffsets.end() - 1);
        for (std::uint32_t i = 0; i < m.links.size(); ++i) {
            m.linkIds[fill[m.links[i].a]++] = i;
            m.linkIds[fill[m.links[i].b]++] = i;
        }
    }

    // === Vertex cells: angle defect, area, clockwise ring of links.
    m.cells.resize(m.pos.size());
    for (const auto vh : mesh.vertices()) {
        DomainCell& c = m.cells[vh.idx()];
        c.position = m.pos[vh.idx()];
        c.boundary = mesh.is_boundary(vh);
        double angles = 0;
        for (auto h = mesh.cvoh_cwiter(vh); h.is_valid(); ++h) {
            const auto eh = mesh.edge_handle(*h);
            const std::uint32_t li = edgeLink[eh.idx()];
            if (li != kNoIndex) c.cycle.push_back(CellStep{li, *h == mesh.halfedge_handle(eh, 0)});
            if (mesh.is_boundary(*h)) continue;
            const auto fh = mesh.face_handle(*h);
            c.area += m.areas[fh.idx()] / 3;
            const auto hn = mesh.next_halfedge_handle(*h);
            const Vec3 a = detail::sub(m.pos[mesh.to_vertex_handle(*h).idx()], c.position);
            const Vec3 b = detail::sub(m.pos[mesh.to_vertex_handle(hn).idx()], c.position);
            angles += std::atan2(detail::norm(detail::cross(a, b)), detail::dot(a, b));
        }
        // Interior: Gaussian curvature 2π − Σ angles; boundary: geodesic curvature π − Σ angles.
        c.angleDefect = (c.boundary ? M_PI : 2 * M_PI) - angles;
    }

    // === Topology.
    m.euler = long(mesh.n_vertices()) - long(mesh.n_edges()) + long(mesh.n_faces());
    {
        std::vector<char> seen(mesh.n_halfedges(), 0);
        for (const auto h : mesh.halfedges()) {
            if (!mesh.is_boundary(h) || seen[h.idx()]) continue;
            ++m.boundaryLoops;
            for (auto k = h; !seen[k.idx()]; k = mesh.next_halfedge_handle(k)) seen[k.idx()] = 1;
        }
    }
}

std::size_t TriangleMeshDomain::sampleCount() const { return mImpl->frames.size(); }
const TangentFrame& TriangleMeshDomain::frame(std::uint32_t s) const { return mImpl->frames[s]; }
double TriangleMeshDomain::sampleArea(std::uint32_t s) const { return mImpl->areas[s]; }

bool TriangleMeshDomain::boundaryTangent(std::uint32_t s, Vec3& tangent) const
{
    const std::uint32_t e = mImpl->boundaryEdgeOf[s];
    if (e == kNoIndex) return false;
    const Mesh& mesh = mImpl->mesh;
    const auto h = mesh.halfedge_handle(Mesh::EdgeHandle(int(e)), 0);
    tangent = detail::normalized(detail::sub(mImpl->pos[mesh.to_vertex_handle(h).idx()],
                                             mImpl->pos[mesh.from_vertex_handle(h).idx()]));
    return true;
}

std::size_t TriangleMeshDomain::linkCount() const { return mImpl->links.size(); }
const DomainLink& TriangleMeshDomain::link(std::uint32_t l) const { return mImpl->links[l]; }

std::vector<std::uint32_t> TriangleMeshDomain::sampleLinks(std::uint32_t s) const
{
    return {mImpl->linkIds.begin() + mImpl->linkOffsets[s],
            mImpl->linkIds.begin() + mImpl->linkOffsets[s + 1]};
}

std::size_t TriangleMeshDomain::cellCount() const { return mImpl->cells.size(); }
const DomainCell& TriangleMeshDomain::cell(std::uint32_t c) const { return mImpl->cells[c]; }
long TriangleMeshDomain::eulerCharacteristic() const { return mImpl->euler; }

Vec2 TriangleMeshDomain::gradient(std::uint32_t s, const std::vector<double>& values) const
{
    // Linear (P1) interpolation: ∇f = Σ_i f_i (n × e_i) / (2A), e_i the edge opposite corner i.
    const auto& v = mImpl->corners[s];
    const TangentFrame& fr = mImpl->frames[s];
    const double A = mImpl->areas[s];
    if (A <= 0) return {0, 0};
    Vec3 g{0, 0, 0};
    for (int i = 0; i < 3; ++i) {
        const Vec3 e = detail::sub(mImpl->pos[v[(i + 2) % 3]], mImpl->pos[v[(i + 1) % 3]]);
        g = detail::add(g, detail::scale(detail::cross(fr.normal, e), values[v[i]] / (2 * A)));
    }
    return {detail::dot(g, fr.e1), detail::dot(g, fr.e2)};
}

std::uint32_t TriangleMeshDomain::cellVertex(std::uint32_t c) const { return mImpl->cellVertex[c]; }
std::uint32_t TriangleMeshDomain::sampleFace(std::uint32_t s) const { return mImpl->sampleFace[s]; }
std::array<std::uint32_t, 3> TriangleMeshDomain::sampleCells(std::uint32_t s) const
{
    return mImpl->corners[s];
}
bool TriangleMeshDomain::sampleHasCell(std::uint32_t s, std::uint32_t c) const
{
    const auto& k = mImpl->corners[s];
    return k[0] == c || k[1] == c || k[2] == c;
}
std::uint32_t TriangleMeshDomain::linkBetween(std::uint32_t a, std::uint32_t b) const
{
    for (std::uint32_t l : sampleLinks(a)) {
        const DomainLink& k = link(l);
        if ((k.a == a && k.b == b) || (k.a == b && k.b == a)) return l;
    }
    return kNoIndex;
}
std::size_t TriangleMeshDomain::boundaryLoops() const { return mImpl->boundaryLoops; }

} // namespace quadcrust::layout
