#pragma once
// Reader for gmsh ASCII meshes, formats 2.2 and 4.1: 8-node quadrilaterals (type 16) make
// the domain, 3-node lines (type 8) in named physical groups make the boundary groups.
// Points (type 15) are ignored. Any other 2D element type, binary files and unknown
// versions are refused with the element id and a hint on how to remesh.
#include "fem/Mesh.hpp"

#include <string>

namespace femxdem::fem {

// Reads, drops unused nodes, and validates (validateMesh). Throws MeshError.
Mesh readGmsh(const std::string& path);

} // namespace femxdem::fem
