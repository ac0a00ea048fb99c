#pragma once
// A REV's state as a VTK PolyData file (.vtp, XML, ASCII) that ParaView opens, and the
// collection (.pvd) that makes a series of them a time series (docs/problems.md, "REV
// snapshots"). In the .vtp:
//   points   the disc centres (absolute, inside the cell), then the far ends of the contacts
//            that cross the periodic boundary (the partner's nearest image), then the four
//            corners of the cell
//   verts    one per disc; lines: one per contact (centre to centre), then the cell outline
//   point data  radius (the disc's radius; 0 at the extra points): ParaView's Glyph filter
//               (a 2D circle or a sphere, scaled by radius) draws the discs; disc (the
//               disc's index; at a contact's far end, the partner's; -1 at the corners)
//   cell data   kind (0 disc, 1 contact, 2 cell outline), f_n (compression positive, what
//               the REV file stores: elastic + cohesive part), f_t, cohesive (1 while the
//               contact's cohesive bond holds); 0 on the cells they do not apply to
#include "batch/RevState.hpp"

#include <string>
#include <utility>
#include <vector>

namespace femxdem::batch {

// The .vtp text of the state.
std::string revSnapshotVtp(const RevState& state);

// The .pvd text of a series: (time, file name relative to the .pvd) per entry.
std::string revSnapshotCollection(const std::vector<std::pair<double, std::string>>& entries);

} // namespace femxdem::batch
