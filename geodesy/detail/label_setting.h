// SPDX-License-Identifier: MPL-2.0
/// @file label_setting.h
/// @brief Internal: the label-setting (Dijkstra-style) driver shared by edge Dijkstra, STVD, the
/// STVD meta-graph, Lanthier's Steiner graph and mesh Fast Marching.
#pragma once

#include "geodesy/surface_distance.h"
#include "geodesy/surface_mesh.h"
#include "io/progress.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

namespace quadcrust::geodesy::detail {

/// @brief Tentative distances, predecessors and final flags of a label-setting search, and the
/// loop that settles nodes in order of distance. What "neighbour" means and how a candidate
/// distance is computed is the caller's relax callable; everything else lives here once, so the
/// algorithms settle nodes in exactly the same order (STVD with k = 1 reproduces Dijkstra
/// bit for bit, predecessors included).
class LabelSetting {
public:
    /// @brief @p n nodes, all at +inf, none final; with @p trackPredecessors false the
    /// predecessor vector stays empty (Lanthier keeps no tree over its Steiner nodes).
    explicit LabelSetting(std::size_t n, bool trackPredecessors = true)
        : distance(n, std::numeric_limits<double>::infinity()),
          predecessor(trackPredecessors ? n : 0, kNone), final(n, 0)
    {
    }

    std::vector<double> distance;           ///< tentative, exact once final
    std::vector<std::uint32_t> predecessor; ///< node the distance came from; kNone for sources
    std::vector<char> final;                ///< 1 once settled

    /// @brief Seeds @p sources at 0 and settles nodes until the queue is empty. For each settled
    /// node v at distance d, calls `relax(v, d, offer)`; `offer(w, t, from)` lowers w to t with
    /// predecessor from if t is smaller than w's tentative distance, and returns whether it did.
    /// Progress goes to @p progress as phase @p phaseName, every 4096 settled nodes.
    template <class Relax>
    void run(const std::vector<std::uint32_t>& sources, ProgressSink* progress,
             const std::string& phaseName, Relax&& relax)
    {
        // Ties in distance pop the smaller node index first: part of the results' definition.
        using Item = std::pair<double, std::uint32_t>;
        std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
        for (std::uint32_t s : sources) {
            distance[s] = 0;
            queue.push({0.0, s});
        }
        const bool track = !predecessor.empty();
        auto offer = [&](std::uint32_t w, double t, std::uint32_t from) -> bool {
            if (!(t < distance[w])) return false;
            distance[w] = t;
            if (track) predecessor[w] = from;
            queue.push({t, w});
            return true;
        };
        ::quadcrust::detail::ProgressPhase phase(progress, phaseName, distance.size());
        std::uint64_t settled = 0;
        while (!queue.empty()) {
            const auto [d, v] = queue.top();
            queue.pop();
            if (final[v]) continue;
            final[v] = 1;
            if ((++settled & 4095) == 0) phase.update(settled);
            relax(v, d, offer);
        }
    }

    /// @brief Moves the distances and predecessors into @p r and fills its summary; the
    /// search is empty afterwards.
    void moveInto(SurfaceDistanceResult& r)
    {
        r.distance = std::move(distance);
        r.predecessor = std::move(predecessor);
        summarize(r);
    }
};

} // namespace quadcrust::geodesy::detail
