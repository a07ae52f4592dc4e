#include "preprocess/scene_import.h"

#include <cmath>
#include <filesystem>
#include <functional>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace hoi::pre {

Status ImportOptions::validate() const {
  if (!std::isfinite(metres_per_unit) || metres_per_unit < 0) {
    return invalid_argument("metres_per_unit must be >= 0 (0 = from the file)");
  }
  return {};
}

Result<geo::TriMesh> import_scene(const std::string& path, const ImportOptions& options,
                                  ImportSummary* summary) {
  HOI_RETURN_IF_ERROR(options.validate());
  if (!std::filesystem::exists(path)) return not_found("mesh file " + path + " does not exist");
  Assimp::Importer importer;
  // Assimp 5.2 applies COLLADA's <unit> and <up_axis> to the root node itself (so a DAE
  // arrives in metres, Y up, and metres_per_unit multiplies on top of that); FBX units come
  // from the file's metadata below.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, false);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    return invalid_argument("mesh file " + path + " could not be read: " + importer.GetErrorString());
  }
  ImportSummary local;
  double unit = options.metres_per_unit;
  if (unit <= 0) {
    unit = 1.0;
    double fbx_scale = 0.0;  // FBX: centimetres per unit
    if (scene->mMetaData != nullptr && scene->mMetaData->Get("UnitScaleFactor", fbx_scale) && fbx_scale > 0) {
      unit = fbx_scale / 100.0;
    }
  }
  local.metres_per_unit = unit;
  Eigen::Matrix3d up = Eigen::Matrix3d::Identity();
  if (options.up == UpAxis::kZ) {
    // Z up -> Y up: (x, y, z) -> (x, z, -y), a quarter turn about +X.
    up << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  }
  geo::TriMesh mesh;
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 world = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      const aiMesh* am = scene->mMeshes[node->mMeshes[m]];
      const auto base = static_cast<std::int32_t>(mesh.positions.size());
      for (unsigned v = 0; v < am->mNumVertices; ++v) {
        const aiVector3D p = world * am->mVertices[v];
        mesh.positions.push_back(unit * (up * Vec3(p.x, p.y, p.z)));
      }
      for (unsigned f = 0; f < am->mNumFaces; ++f) {
        const aiFace& face = am->mFaces[f];
        if (face.mNumIndices != 3) {
          ++local.dropped_faces;
          continue;
        }
        mesh.triangles.push_back({base + static_cast<std::int32_t>(face.mIndices[0]),
                                  base + static_cast<std::int32_t>(face.mIndices[1]),
                                  base + static_cast<std::int32_t>(face.mIndices[2])});
      }
      ++local.meshes;
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], world);
  };
  visit(scene->mRootNode, aiMatrix4x4());
  if (mesh.triangles.empty()) return invalid_argument("mesh file " + path + " has no triangles");
  HOI_RETURN_IF_ERROR(geo::check_indices_and_finite(mesh).with_context(path));
  if (summary != nullptr) *summary = local;
  return mesh;
}

}  // namespace hoi::pre
