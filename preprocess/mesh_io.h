#pragma once
/// \file
/// Triangle-mesh files through OpenMesh: OBJ, PLY, STL, OFF (chosen by extension). Vertex
/// order is kept as in the file, which is what lets two files share one connectivity.

#include <string>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

/// Reads a triangle mesh; polygons are fan-triangulated. Fails on missing files, unknown
/// formats, empty meshes and non-finite coordinates, and when OpenMesh had to drop faces
/// (non-manifold input), since a silently changed connectivity would break correspondence.
Result<geo::TriMesh> read_tri_mesh(const std::string& path);

/// Writes a triangle mesh; the format follows the extension.
Status write_tri_mesh(const std::string& path, const geo::TriMesh& mesh);

}  // namespace hoi::pre
