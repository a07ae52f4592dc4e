// Fuzz target: the VMC input's decoder (server/vmc_decoder.h) — any bytes as a datagram from a
// configured sender, folded into a sender's state that lives across inputs (as it does in the
// daemon), and every complete frame turned into a rig and a pose of it. Nothing may crash; a
// refused datagram leaves the state as it was.
#include <lo/lo.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "core/assets/sit_motion.h"
#include "core/body/joint_map.h"
#include "server/vmc_decoder.h"
#include "server/vmc_encoder.h"
#include "tests/fuzz/fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static auto* state = new hoi::srv::VmcState();  // outlives every input
  const hoi::srv::VmcState before = *state;
  // OSC packets are multiples of 4 bytes: padding most inputs to one lets mutations that
  // insert or erase bytes reach the parser instead of the length check.
  std::string datagram(reinterpret_cast<const char*>(data), size);
  if (size > 0 && (data[0] & 3) != 0) datagram.resize((size + 3) / 4 * 4, '\0');
  auto sum = hoi::srv::decode_vmc_datagram(datagram.data(), datagram.size(), state);
  if (!sum.ok()) {
    if (std::memcmp(&before.has_bone, &state->has_bone, sizeof before.has_bone) != 0 ||
        before.bone_positions != state->bone_positions) {
      std::abort();  // a refused datagram changed the state
    }
    return 0;
  }
  if (sum->frame_end) {
    auto rig = hoi::srv::make_vmc_rig(*state);
    if (rig.ok()) {
      hoi::body::Pose pose = hoi::body::Pose::rest(rig->skeleton);
      hoi::srv::vmc_pose(*rig, *state, &pose);
      for (const auto& q : pose.local_rotations) {
        if (std::abs(q.norm() - 1.0) > 1e-6) std::abort();  // the decoder normalizes
      }
    }
  }
  if ((size & 63) == 0) *state = hoi::srv::VmcState{};  // now and then a fresh sender
  return 0;
}

std::vector<std::string> hoi_fuzz_seeds() {
  std::vector<std::string> seeds;
  // Real bundles: the daemon's own VMC output of the sit-down (liblo-built), as a VMC app
  // sends them (root, 22 bones, OK, time).
  const hoi::body::Motion m = hoi::assets::make_sit_down_motion();
  auto roles = hoi::body::make_smpl_joint_map(m.skeleton, "auto");
  auto enc = hoi::srv::VmcEncoder::create(m.skeleton, *roles);
  if (!enc.ok()) std::abort();
  hoi::body::FkState fk;
  fk.resize(m.skeleton.num_joints());
  for (const std::size_t f : {0u, 50u}) {
    hoi::body::forward_kinematics(m.skeleton, m.frames[f % m.frames.size()], &fk);
    seeds.emplace_back((*enc)->encode(fk, 0.5 * static_cast<double>(f)));
  }
  // A nested bundle with a finger bone, a blend shape and a VMC 2.5 OK; and a lone message.
  lo_bundle outer = lo_bundle_new(LO_TT_IMMEDIATE);
  lo_bundle inner = lo_bundle_new(LO_TT_IMMEDIATE);
  lo_message finger = lo_message_new();
  lo_message_add(finger, "sfffffff", "LeftIndexProximal", 0.03f, 0.0f, 0.0f, 0.0f, 0.0f, 0.38f,
                 0.92f);
  lo_message blend = lo_message_new();
  lo_message_add(blend, "sf", "A", 0.25f);
  lo_message ok = lo_message_new();
  lo_message_add(ok, "iiii", 1, 3, 0, 1);
  lo_bundle_add_message(inner, "/VMC/Ext/Bone/Pos", finger);
  lo_bundle_add_message(inner, "/VMC/Ext/Blend/Val", blend);
  lo_bundle_add_bundle(outer, inner);
  lo_bundle_add_message(outer, "/VMC/Ext/OK", ok);
  std::string nested(lo_bundle_length(outer), '\0');
  lo_bundle_serialise(outer, nested.data(), nullptr);
  lo_bundle_free_recursive(outer);
  seeds.push_back(nested);
  lo_message t = lo_message_new();
  lo_message_add_float(t, 1.5f);
  std::string lone(lo_message_length(t, "/VMC/Ext/T"), '\0');
  lo_message_serialise(t, "/VMC/Ext/T", lone.data(), nullptr);
  lo_message_free(t);
  seeds.push_back(lone);
  return seeds;
}
