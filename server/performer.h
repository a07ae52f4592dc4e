#pragma once
/// \file
/// One performer: a person streamed by a rig and retargeted onto a pair's target object.
///
/// Frames come in on the rig's I/O strand (submit) into a small ring of preallocated slots;
/// the solve runs on the worker pool (run), one frame per task, so performers take turns
/// fairly. With latest_frame_wins the ring has one slot and a newer frame replaces an
/// unsolved one (counted as stale); otherwise frames queue up to limits.frame_queue and the
/// oldest drops on overflow. Nothing on this path allocates but the outbound message.
///
/// The performer outlives its rig connection for limits.performer_linger_s, so a rig that
/// reconnects resumes it (the retargeter's warm start and follower state continue).
///
/// Thread safety: submit/attach/detach from I/O strands, run from one worker at a time
/// (the `scheduled_` flag), the rest under `mu_`.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/retarget/retargeter.h"
#include "server/counters.h"
#include "server/message.h"
#include "server/pair_runtime.h"
#include "server/vmc_encoder.h"

namespace hoi::srv {

class Room;

class Performer : public std::enable_shared_from_this<Performer> {
 public:
  /// `queue` ≥ 1 frames (1 = latest frame wins).
  static Result<std::shared_ptr<Performer>> create(std::string name, body::Skeleton skeleton,
                                                   std::string joint_map,
                                                   std::shared_ptr<const PairRuntime> pair,
                                                   int queue, Room* room, Counters* counters);

  const std::string& name() const { return name_; }
  const body::Skeleton& skeleton() const { return skeleton_; }
  const std::string& joint_map() const { return joint_map_; }
  /// The pair's id never changes; its runtime (map, options, placements) may (switch_pair).
  const std::string& pair_id() const { return pair_id_; }
  std::shared_ptr<const PairRuntime> pair() const;

  /// Gives the performer a new runtime of its pair (a replaced map): builds the new
  /// retargeter here, on the caller's thread, and hands it to the worker, which switches at
  /// the next frame boundary. Queued frames stay queued: none is lost.
  Status switch_pair(std::shared_ptr<const PairRuntime> pair);

  /// I/O side: validates and queues a frame. invalid_argument for a refused frame (the
  /// caller answers with an Error), ok otherwise (including counted drops).
  Status submit(const hoi::v1::SkeletonFrame& frame, std::int64_t receive_us);

  /// At most `hz` frames per second (a token bucket holding one second's worth); 0: none.
  void set_rate_limit(double hz);

  /// Rig lifecycle. attach fails (already_exists) while another live rig drives it.
  Status attach(std::uint64_t session);
  void detach(std::uint64_t session, std::int64_t now_us);
  /// Detached since this time (µs), or -1 while attached.
  std::int64_t detached_since() const;

  /// Worker side: solves the oldest queued frame and publishes the pose.
  void run();

  /// The PerformerInfo envelope (active or not).
  OutMessagePtr info(bool active) const;

  struct Stats {
    std::uint64_t frames = 0, solved = 0, dropped = 0;
    double last_solve_us = 0;
    std::size_t queued = 0;  ///< frames waiting for the solver now
  };
  Stats stats() const;

 private:
  struct Slot {
    body::Pose pose;
    std::uint64_t sequence = 0;
    std::int64_t capture_us = 0;
    std::int64_t receive_us = 0;
    // SkeletonFrame.source_object_pose: the source object in the capture frame at this frame.
    bool has_source_object = false;
    Placement capture_from_source;
  };
  Performer() = default;

  std::string name_;
  body::Skeleton skeleton_;
  std::string joint_map_;
  std::string pair_id_;
  retarget::RoleSet roles_;
  // Written by the worker under mu_ (at a switch), read by it without the lock, by others
  // with it.
  std::vector<int> role_joints_;  ///< SMPL-22 role → skeleton joint (-1: none), for PerformerInfo
  std::shared_ptr<const PairRuntime> pair_;
  Room* room_ = nullptr;
  Counters* counters_ = nullptr;
  std::unique_ptr<retarget::Retargeter> retargeter_;

  mutable std::mutex mu_;
  std::vector<Slot> ring_;  // preallocated; [head_, head_ + count_) hold frames
  std::size_t head_ = 0, count_ = 0;
  bool scheduled_ = false;
  bool has_sequence_ = false;
  std::uint64_t last_sequence_ = 0;
  std::uint64_t session_ = 0;  // attached rig, 0 when none
  std::int64_t detached_since_us_ = -1;
  Stats stats_;
  double rate_hz_ = 0, bucket_ = 0;
  std::int64_t bucket_us_ = 0;
  std::shared_ptr<const PairRuntime> pending_pair_;
  std::unique_ptr<retarget::Retargeter> pending_retargeter_;

  // Worker-only state (one worker at a time).
  Slot work_;
  body::Pose avatar_, out_;
  body::FkState fk_;
  hoi::v1::Envelope envelope_;
  // outputs.vmc: the avatar as a VMC bundle (null when the skeleton has no humanoid Hips).
  std::unique_ptr<VmcEncoder> vmc_;
  std::int64_t created_us_ = 0;  // /VMC/Ext/T counts from here
};

}  // namespace hoi::srv
