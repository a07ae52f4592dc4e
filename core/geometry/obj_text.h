#pragma once
/// \file
/// Wavefront OBJ text → triangle mesh, exactly as the file has it: every `v` (three finite
/// coordinates) and every `f` (three or more indices, 1-based or negative = relative, each
/// optionally `i/t`, `i//n` or `i/t/n`; polygons become fans). A raw object is a soup: faces
/// that share an edge three times, duplicates and unreferenced vertices are all kept (a
/// half-edge reader such as OpenMesh's refuses a soup's fans and duplicates vertices around
/// them). Other lines (`vt`, `vn`, `o`, `g`, `usemtl`, comments) are skipped. A malformed `v`
/// or `f` line is an error naming `name:line`.
#include <string_view>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::geo {

Result<TriMesh> parse_obj(std::string_view text, std::string_view name);

}  // namespace hoi::geo
