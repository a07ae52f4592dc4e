#include "preprocess/mesh_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

// OpenMesh's readers parse coordinates as single-precision floats, so a round trip keeps
// order and connectivity exactly and positions to float precision (~1e-7 relative).
TEST(MeshIo, RoundTripKeepsOrderConnectivityAndFloatPrecision) {
  const geo::TriMesh chair = test::chair({.seat_height_m = 0.4123456789}, 1);
  for (const char* ext : {".obj", ".off", ".ply"}) {
    const std::string path = temp_path(std::string("chair") + ext);
    ASSERT_TRUE(write_tri_mesh(path, chair).ok()) << ext;
    auto read = read_tri_mesh(path);
    ASSERT_TRUE(read.ok()) << ext << ": " << read.status().to_string();
    EXPECT_EQ(read->triangles, chair.triangles) << ext;
    ASSERT_EQ(read->positions.size(), chair.positions.size());
    for (std::size_t i = 0; i < chair.positions.size(); ++i) {
      EXPECT_LT((read->positions[i] - chair.positions[i]).norm(), 1e-6) << ext << " vertex " << i;
    }
  }
}

TEST(MeshIo, BadFilesGiveClearErrors) {
  auto missing = read_tri_mesh(temp_path("does_not_exist.obj"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  auto ext = read_tri_mesh(temp_path("mesh.xyz"));
  EXPECT_FALSE(ext.ok());
  const std::string garbage = temp_path("garbage.obj");
  std::ofstream(garbage) << "this is not a mesh\n\x01\x02\x03";
  EXPECT_FALSE(read_tri_mesh(garbage).ok());
  const std::string empty = temp_path("empty.off");
  std::ofstream(empty) << "OFF\n0 0 0\n";
  EXPECT_FALSE(read_tri_mesh(empty).ok());
  // A non-manifold fan (three triangles on one edge, a soup's everyday case), a quad, negative
  // and v/vt/vn indices: every face is kept as the file has it, vertices are not duplicated.
  const std::string nm = temp_path("nonmanifold.obj");
  std::ofstream(nm) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
                       "f 1 2 3\nf 2 1 4\nf 1/1 2//2 5/3/3\nf -5 -4 -3 -2\n";
  auto r = read_tri_mesh(nm);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->num_vertices(), 5u);
  ASSERT_EQ(r->num_triangles(), 5u);
  EXPECT_EQ(r->triangles[2], (std::array<std::int32_t, 3>{0, 1, 4}));
  EXPECT_EQ(r->triangles[3], (std::array<std::int32_t, 3>{0, 1, 2}));
  EXPECT_EQ(r->triangles[4], (std::array<std::int32_t, 3>{0, 2, 3}));
  // Indices out of range or malformed: the line is named.
  const std::string range = temp_path("range.obj");
  std::ofstream(range) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
  auto q = read_tri_mesh(range);
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.status().message().find("range.obj:4: face index 4 out of range"), std::string::npos)
      << q.status().message();
  const std::string two = temp_path("two.obj");
  std::ofstream(two) << "v 0 0 0\nv 1 0 0\nf 1 2\n";
  EXPECT_FALSE(read_tri_mesh(two).ok());
  const std::string word = temp_path("word.obj");
  std::ofstream(word) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n";
  EXPECT_FALSE(read_tri_mesh(word).ok());
  const std::string nan = temp_path("nan.obj");
  std::ofstream(nan) << "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n";
  EXPECT_FALSE(read_tri_mesh(nan).ok());
}

TEST(MeshIo, ReadsRealStlFromSharedData) {
  const std::string path = std::string(HOI_SHARED_DATA_DIR) +
                           "/objects/bikes/pybullet_bicycle/files/handlebar_scaled.stl";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data";
  auto m = read_tri_mesh(path);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  // SOURCES.md: 4042 triangles, 2013 welded vertices.
  EXPECT_GT(m->num_triangles(), 3900u);
  EXPECT_LT(m->num_vertices(), 12126u);
}

}  // namespace
}  // namespace hoi::pre
