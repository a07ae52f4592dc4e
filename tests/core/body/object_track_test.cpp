// Object tracks (a held object's pose per frame): the CSV round trip and its refusals.
#include "core/body/object_track.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace hoi::body {
namespace {

std::string write(const std::string& name, const std::string& text) {
  std::string path = (std::filesystem::path(::testing::TempDir()) / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(ObjectTrack, RoundTripsAndNormalizes) {
  std::vector<RigidPose> track(3);
  for (std::size_t f = 0; f < track.size(); ++f) {
    track[f].position = Vec3(0.1 * f, 0.8, -0.2);
    track[f].rotation = Eigen::AngleAxisd(0.3 * f, Vec3(1, 1, 0).normalized());
  }
  const std::string path = write("track.csv", object_track_csv(track));
  auto back = read_object_track(path, 3);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  for (std::size_t f = 0; f < track.size(); ++f) {
    EXPECT_LT(((*back)[f].position - track[f].position).norm(), 1e-6);
    EXPECT_LT((*back)[f].rotation.angularDistance(track[f].rotation), 1e-8);
  }
  // CRLF line ends and a quaternion of norm 2 are read; the quaternion comes back unit.
  auto crlf =
      read_object_track(write("crlf.csv", "frame,x,y,z,qx,qy,qz,qw\r\n0,1,2,3,0,0,0,2\r\n"), 1);
  ASSERT_TRUE(crlf.ok()) << crlf.status().to_string();
  EXPECT_EQ((*crlf)[0].position, Vec3(1, 2, 3));
  EXPECT_DOUBLE_EQ((*crlf)[0].rotation.w(), 1.0);
}

TEST(ObjectTrack, RefusesWhatIsNotATrackOfTheMotion) {
  const std::string header = "frame,x,y,z,qx,qy,qz,qw\n";
  struct Case {
    const char* body;
    std::size_t frames;
    const char* message;
  };
  for (const Case& c : {
           Case{"0,0,0,0,0,0,0,1\n", 2, "has 1 frames; the motion has 2"},
           Case{"0,0,0,0,0,0,1\n", 1, ":2: expected FRAME,X,Y,Z,QX,QY,QZ,QW"},
           Case{"0,0,0,0,0,0,0,1,9\n", 1, ":2: expected FRAME"},
           Case{"1,0,0,0,0,0,0,1\n", 1, "frame 1 where frame 0 comes next"},
           Case{"0,nan,0,0,0,0,0,1\n", 1, "not a pose"},
           Case{"0,0,2000,0,0,0,0,1\n", 1, "not a pose"},
           Case{"0,0,0,0,0,0,0,0.1\n", 1, "not a pose"},
       }) {
    auto r = read_object_track(write("bad.csv", header + c.body), c.frames);
    ASSERT_FALSE(r.ok()) << c.body;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << c.body;
    EXPECT_NE(r.status().message().find(c.message), std::string::npos) << r.status().message();
  }
  EXPECT_EQ(read_object_track("/nonexistent/track.csv", 1).status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace hoi::body
