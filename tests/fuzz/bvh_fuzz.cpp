// Fuzz target: BVH parsing (hoi-rig, hoi-retarget and the evaluation read user files) never
// crashes; what it accepts is a consistent motion that formats and parses back.
#include <cmath>
#include <string_view>

#include "core/body/bvh.h"
#include "tests/fuzz/fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto m = hoi::body::parse_bvh(std::string_view(reinterpret_cast<const char*>(data), size), 0.01);
  if (!m.ok()) {
    if (m.status().message().empty()) __builtin_trap();
    return 0;
  }
  const int joints = m->skeleton.num_joints();
  if (joints <= 0) __builtin_trap();
  for (const auto& f : m->frames) {
    if (static_cast<int>(f.local_rotations.size()) != joints || !f.root_position.allFinite())
      __builtin_trap();
  }
  // What was accepted writes out and reads back with the same shape.
  auto again = hoi::body::parse_bvh(hoi::body::format_bvh(*m, 0.01), 0.01);
  if (!again.ok() || again->skeleton.num_joints() != joints ||
      again->frames.size() != m->frames.size()) {
    __builtin_trap();
  }
  return 0;
}

std::vector<std::string> hoi_fuzz_seeds() {
  return {
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n"
      "  JOINT Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    End Site\n    {\n      OFFSET 0 10 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: "
      "0.0333333\n"
      "0 90 0 0 0 0 0 0 0\n1 91 0 10 -5 3 20 0 0\n",
      "HIERARCHY\nROOT pelvis\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Xrotation "
      "Yrotation Zrotation\n"
      "JOINT l_hip\n{\nOFFSET 8 -5 0\nCHANNELS 3 Xrotation Yrotation Zrotation\nEnd "
      "Site\n{\nOFFSET 0 -40 0\n}\n}\n"
      "JOINT r_hip\n{\nOFFSET -8 -5 0\nCHANNELS 3 Xrotation Yrotation Zrotation\nEnd "
      "Site\n{\nOFFSET 0 -40 0\n}\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n0 95 0 0 0 0 10 0 0 -10 0 0\n",
  };
}
