#include "preprocess/scene_import.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

namespace hoi::pre {

ColladaAsset read_collada_asset(const std::string& path) {
  ColladaAsset asset;
  std::ifstream in(path, std::ios::binary);
  if (!in) return asset;
  // <asset> comes first in a COLLADA document; 256 KiB covers it with any sane header.
  std::string head(256 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::size_t asset_begin = head.find("<asset");
  if (asset_begin == std::string::npos) return asset;
  const std::size_t asset_end = std::min(head.find("</asset>", asset_begin), head.size());
  const std::string_view block(head.data() + asset_begin, asset_end - asset_begin);
  if (const std::size_t u = block.find("<unit"); u != std::string_view::npos) {
    const std::size_t close = block.find('>', u);
    const std::string_view tag =
        block.substr(u, close == std::string_view::npos ? std::string_view::npos : close - u);
    if (const std::size_t m = tag.find("meter"); m != std::string_view::npos) {
      std::size_t q = tag.find_first_of("\"'", m);
      if (q != std::string_view::npos) {
        const std::string number(tag.substr(q + 1, 40));
        char* end = nullptr;
        const double v = std::strtod(number.c_str(), &end);
        if (end != number.c_str() && std::isfinite(v) && v > 0) asset.metres_per_unit = v;
      }
    }
  }
  if (const std::size_t u = block.find("<up_axis>"); u != std::string_view::npos) {
    std::size_t i = u + 9;
    while (i < block.size() && std::isspace(static_cast<unsigned char>(block[i]))) ++i;
    if (i < block.size()) {
      const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(block[i])));
      if (c == 'X' || c == 'Y' || c == 'Z') asset.up = c;
    }
  }
  return asset;
}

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
  // Assimp 5.2 applies COLLADA's <unit> and <up_axis> to the root node itself (a DAE arrives
  // in metres, Y up) and has no switch to turn the unit off; below, an explicit unit or up
  // axis for a DAE replaces Assimp's. FBX units come from the file's metadata below.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, false);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    return invalid_argument("mesh file " + path +
                            " could not be read: " + importer.GetErrorString());
  }
  ImportSummary local;
  // Z up -> Y up: (x, y, z) -> (x, z, -y), a quarter turn about +X (Assimp's own for COLLADA).
  Eigen::Matrix3d z_to_y;
  z_to_y << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  double unit = options.metres_per_unit;
  Eigen::Matrix3d up = Eigen::Matrix3d::Identity();
  if (options.up == UpAxis::kZ) up = z_to_y;
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".dae") {
    // Assimp has already scaled by <unit meter> and turned <up_axis> to Y; what the options
    // say is about the file's own numbers, so undo Assimp's part where they speak.
    const ColladaAsset asset = read_collada_asset(path);
    local.metres_per_unit = asset.metres_per_unit;
    if (unit > 0) {
      local.metres_per_unit = unit;
      unit /= asset.metres_per_unit;
    } else {
      unit = 1.0;
    }
    if (options.up == UpAxis::kFromFile) {
      up.setIdentity();
    } else if (asset.up == 'X') {
      // Assimp turns X_UP its own way; undoing it is not implemented, so say so.
      return invalid_argument("mesh file " + path +
                              " says <up_axis>X_UP</up_axis>: use up: file for it");
    } else {
      const Eigen::Matrix3d assimp_turn = asset.up == 'Z' ? z_to_y : Eigen::Matrix3d::Identity();
      up = up * assimp_turn.transpose();
    }
  } else {
    if (unit <= 0) {
      unit = 1.0;
      double fbx_scale = 0.0;  // FBX: centimetres per unit
      if (scene->mMetaData != nullptr && scene->mMetaData->Get("UnitScaleFactor", fbx_scale) &&
          fbx_scale > 0) {
        unit = fbx_scale / 100.0;
      }
    }
    local.metres_per_unit = unit;
  }
  geo::TriMesh mesh;
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node,
                                                                     const aiMatrix4x4& parent) {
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
