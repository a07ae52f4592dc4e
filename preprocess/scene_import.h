#pragma once
/// \file
/// Raw object meshes as users bring them — OBJ, PLY, STL, OFF, glTF/GLB, COLLADA, FBX —
/// through Assimp: every mesh of the scene merged into one triangle soup with its node
/// transform applied, converted to metres and +Y up. Nothing is repaired here (holes, extra
/// components, duplicate or flipped faces stay); that is mesh cleanup's job.

#include <string>

#include "core/common/status.h"
#include "core/geometry/tri_mesh.h"

namespace hoi::pre {

enum class UpAxis : std::uint8_t {
  kFromFile,  ///< trust the file (glTF is Y up by spec; COLLADA says so in <up_axis>)
  kY,
  kZ,  ///< rotate Z up to Y up
};

struct ImportOptions {
  /// Metres per file unit, of the numbers written in the file; 0 takes the file's own unit
  /// where it states one (COLLADA <unit meter>, FBX UnitScaleFactor, glTF: metres) and 1
  /// otherwise (OBJ, PLY, STL and OFF have none). For COLLADA an explicit value replaces
  /// <unit> (Assimp applies <unit> itself; import_scene undoes that).
  double metres_per_unit = 0.0;
  /// The file's up axis; for COLLADA an explicit y or z replaces <up_axis> (refused for an
  /// X_UP file, whose turn Assimp applies its own way: use kFromFile there).
  UpAxis up = UpAxis::kFromFile;

  Status validate() const;
};

struct ImportSummary {
  int meshes = 0;                ///< meshes merged
  int dropped_faces = 0;         ///< points and lines skipped (only triangles are kept)
  double metres_per_unit = 1.0;  ///< the unit applied
};

/// What a COLLADA file's <asset> says: metres per unit (1 when absent) and the up axis
/// ('X', 'Y' or 'Z'; 'Y' when absent). Reads only the file's head; never fails.
struct ColladaAsset {
  double metres_per_unit = 1.0;
  char up = 'Y';
};
ColladaAsset read_collada_asset(const std::string& path);

/// Loads `path` as one triangle soup in metres, +Y up. Fails on missing or unreadable files,
/// scenes without triangles and non-finite coordinates.
Result<geo::TriMesh> import_scene(const std::string& path, const ImportOptions& options = {},
                                  ImportSummary* summary = nullptr);

}  // namespace hoi::pre
