// SPDX-License-Identifier: MPL-2.0
/// @file covering.h
/// @brief The branched coverings M4 and M2 of a surface defined by a cross field (thesis 5.1.3,
/// after Kälberer, Nieser, Polthier, "QuadCover", EG 2007 [KNP07]): on M4 the cross field
/// becomes one smooth direction field, on M2 one smooth line field; the branch points sit at
/// the field's singularities.
///
/// Vocabulary (SurfaceDomain terms, see surface_domain.h):
/// - a *lifted sample* is a pair (sample, sheet): sheet i carries the direction
///   theta[sample] + i·π/2 of the cross (on M2, the line through it; sheets are i mod 2);
/// - a *lifted link* joins (a, i) to (b, i − periodJump) across link a→b: the direction of
///   sheet i carried to b by the connection is the one of sheet i − periodJump there, up to the
///   link's smoothness residual (CrossField's convention);
/// - a *lifted cell* is one branch of the covering over a cell: the lifted samples around the
///   cell joined by its lifted links. Walking once round an interior cell in the direction of
///   its DomainCell::cycle advances the sheet by the monodromy −(index in quarters) mod n, so a
///   cell of index ±1/4 has one lifted cell on M4 (a branch point of ramification 4) and a cell
///   of index ±1/2 has two (ramification 2 each).
/// On a triangle mesh the lifted samples are the triangles of the covering mesh and the lifted
/// cells its vertices (liftTriangleMesh()).
#pragma once

#include "io/raw_geometry.h"
#include "layout/surface_domain.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace quadcrust::layout {

struct CrossField;
class TriangleMeshDomain;

/// @brief The n-sheeted branched covering (n = 4: M4, n = 2: M2) of a domain by a cross field.
///
/// Immutable after construction; safe to query from several threads. Lifted sample ids are
/// sample·n + sheet.
class BranchedCovering {
public:
    /// @param sheets 4 for M4 (direction field), 2 for M2 (line field)
    /// @throw InputError if @p sheets is neither 2 nor 4, or the field's sizes do not match the
    ///        domain (theta per sample, periodJump per link)
    BranchedCovering(const SurfaceDomain& domain, const CrossField& field, int sheets);

    int sheets() const { return mSheets; }

    /// @name Lifted samples
    /// @{
    std::size_t liftedSampleCount() const { return mSampleCount * std::size_t(mSheets); }
    /// @brief Id of (sample, sheet); the sheet is taken modulo sheets().
    std::uint32_t liftedSample(std::uint32_t sample, int sheet) const
    {
        return sample * std::uint32_t(mSheets) + std::uint32_t(wrapSheet(sheet));
    }
    std::uint32_t sampleOf(std::uint32_t ls) const { return ls / std::uint32_t(mSheets); }
    int sheetOf(std::uint32_t ls) const { return int(ls % std::uint32_t(mSheets)); }
    /// @brief Deck transformation: the same sample, sheet + @p turns (M4: a quarter turn of the
    /// direction per turn, two turns reverse it; M2: one turn swaps the two lines).
    std::uint32_t deck(std::uint32_t ls, int turns = 1) const
    {
        return liftedSample(sampleOf(ls), sheetOf(ls) + turns);
    }
    /// @brief Angle of the lifted direction (M4) or line (M2) in the sample's frame (radians):
    /// theta[sample] + sheet·π/2.
    double angle(std::uint32_t ls) const;
    /// @brief The lifted direction (M4) or a unit vector along the lifted line (M2), world space.
    Vec3 direction(std::uint32_t ls) const;
    /// @}

    /// @name Lifted links
    /// @{
    /// @brief Sheet reached at the other end of link @p link from sheet @p sheet at its sample
    /// @p from (which must be link.a or link.b).
    int stepSheet(std::uint32_t link, std::uint32_t from, int sheet) const;
    /// @brief The lifted sample across @p link from lifted sample @p ls (whose sample must be an
    /// end of the link).
    std::uint32_t step(std::uint32_t ls, std::uint32_t link) const;
    /// @}

    /// @name Connected components of the covering (through lifted links)
    /// @{
    std::size_t componentCount() const { return mComponentCount; }
    std::uint32_t component(std::uint32_t ls) const { return mComponent[ls]; }
    /// @}

    /// @name Lifted cells (branches over cells)
    /// @{
    std::size_t liftedCellCount() const { return mLiftedCellCell.size(); }
    /// @brief Lifted cells over cell @p c: ids [liftedCellBegin(c), liftedCellEnd(c)).
    std::uint32_t liftedCellBegin(std::uint32_t c) const { return mCellLiftedBegin[c]; }
    std::uint32_t liftedCellEnd(std::uint32_t c) const { return mCellLiftedBegin[c + 1]; }
    std::uint32_t cellOf(std::uint32_t lc) const { return mLiftedCellCell[lc]; }
    /// @brief Ramification index: how many times the lifted cell's ring winds round the cell's
    /// ring (1 for a regular point, n/gcd(n, monodromy) above an interior cell).
    int ramification(std::uint32_t lc) const { return mRamification[lc]; }
    /// @brief Lifted cell over @p cell that contains lifted sample @p ls, or kNoIndex if the
    /// sample of @p ls is not on the cell's cycle (e.g. the only triangle at a boundary vertex).
    std::uint32_t liftedCell(std::uint32_t cell, std::uint32_t ls) const;
    /// @brief Deck transformation of a lifted cell: the one containing deck(ls, turns) for its
    /// lifted samples.
    std::uint32_t deckCell(std::uint32_t lc, int turns = 1) const;
    /// @brief Sheet advance after walking once round interior cell @p c along its cycle,
    /// in [0, sheets()); 0 for boundary cells.
    int monodromy(std::uint32_t c) const { return mMonodromy[c]; }
    /// @brief Euler characteristic of the covering by Riemann–Hurwitz:
    /// n·χ(M) − Σ over lifted cells (ramification − 1).
    long eulerCharacteristic() const { return mEuler; }
    /// @}

    /// @name The base
    /// @{
    const SurfaceDomain& domain() const { return *mDomain; }
    const CrossField& field() const { return *mField; }
    /// @}

private:
    int wrapSheet(int s) const { return ((s % mSheets) + mSheets) % mSheets; }

    const SurfaceDomain* mDomain;
    const CrossField* mField;
    int mSheets;
    std::size_t mSampleCount;
    std::vector<std::uint32_t> mComponent;
    std::size_t mComponentCount = 0;
    // Per cell: ring samples (CSR) and, per ring sample and sheet, the lifted cell id.
    std::vector<std::uint32_t> mRingBegin, mRingSample, mRingLifted;
    std::vector<std::uint32_t> mCellLiftedBegin, mLiftedCellCell;
    std::vector<int> mRamification, mMonodromy;
    long mEuler = 0;
};

/// @brief The covering of a triangle mesh as a triangle mesh of its own.
struct LiftedTriangleMesh {
    /// Positions (copies of the base vertex positions) and one triangle per lifted sample, in
    /// lifted-sample order, oriented like the base triangle.
    io::RawGeometry geometry;
    /// Base cell (TriangleMeshDomain cell = mesh vertex) of each lifted vertex.
    std::vector<std::uint32_t> vertexCell;
    /// Lifted cell of each lifted vertex; vertices ≥ covering.liftedCellCount() are the copies
    /// of cells whose only triangle is not on their cycle (kNoIndex here).
    std::vector<std::uint32_t> vertexLiftedCell;
    /// Ramification index per lifted vertex.
    std::vector<int> vertexRamification;
    /// Base edges whose two ends are both branched. Their lifted copies share both end
    /// vertices, so the covering mesh is a simplicial surface only when this is 0 (thesis 5.2
    /// assumes no two singularities share an edge and splits such edges first).
    std::size_t adjacentBranchEdges = 0;
};

/// @brief Builds the covering mesh: lifted vertex = lifted cell, lifted triangle = lifted
/// sample, corners from TriangleMeshDomain::sampleCells().
/// @param covering a covering built on @p domain
LiftedTriangleMesh liftTriangleMesh(const TriangleMeshDomain& domain, const BranchedCovering& covering);

} // namespace quadcrust::layout
