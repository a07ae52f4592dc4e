#include "server/performer.h"

#include "core/body/joint_map.h"
#include "protocol/codec.h"
#include "server/room.h"

namespace hoi::srv {

Result<std::shared_ptr<Performer>> Performer::create(std::string name, body::Skeleton skeleton,
                                                     std::string joint_map,
                                                     std::shared_ptr<const PairRuntime> pair,
                                                     int queue, Room* room, Counters* counters) {
  HOI_ASSIGN_OR_RETURN(body::JointMap roles,
                       body::make_smpl_joint_map(skeleton, joint_map.empty() ? "auto" : joint_map));
  const retarget::RoleSet role_set = retarget::smpl_roles(roles);
  HOI_ASSIGN_OR_RETURN(
      auto rt, retarget::Retargeter::create(skeleton, role_set, pair->model, pair->options));
  std::shared_ptr<Performer> p(new Performer());
  p->name_ = std::move(name);
  p->skeleton_ = std::move(skeleton);
  p->joint_map_ = joint_map.empty() ? "auto" : std::move(joint_map);
  p->pair_id_ = pair->config.id;
  p->roles_ = role_set;
  p->role_joints_ = roles.role_to_joint;
  p->pair_ = std::move(pair);
  p->room_ = room;
  p->counters_ = counters;
  p->retargeter_ = std::move(rt);
  if (auto vmc = VmcEncoder::create(p->skeleton_, roles); vmc.ok()) p->vmc_ = std::move(*vmc);
  p->created_us_ = now_us();
  const body::Pose rest = body::Pose::rest(p->skeleton_);
  p->ring_.resize(static_cast<std::size_t>(std::max(queue, 1)));
  for (Slot& s : p->ring_) s.pose = rest;
  p->work_.pose = rest;
  p->avatar_ = rest;
  p->out_ = rest;
  p->fk_.resize(p->skeleton_.num_joints());
  // Size the outbound envelope's arrays once; clear() keeps their capacity.
  hoi::v1::AvatarPose* pose = p->envelope_.mutable_pose();
  const int n = p->skeleton_.num_joints();
  pose->mutable_root_position_m()->Reserve(3);
  pose->mutable_local_rotations()->Reserve(4 * n);
  pose->mutable_joint_positions_m()->Reserve(3 * n);
  pose->set_performer(p->name_);
  pose->set_pair_id(p->pair_->config.id);
  return p;
}

std::shared_ptr<const PairRuntime> Performer::pair() const {
  std::lock_guard lock(mu_);
  return pair_;
}

Status Performer::switch_pair(std::shared_ptr<const PairRuntime> pair) {
  if (pair->config.id != pair_id_) return invalid_argument("switch_pair: another pair's runtime");
  HOI_ASSIGN_OR_RETURN(auto rt,
                       retarget::Retargeter::create(skeleton_, roles_, pair->model, pair->options));
  std::lock_guard lock(mu_);
  pending_pair_ = std::move(pair);
  pending_retargeter_ = std::move(rt);
  return Status();
}

void Performer::set_rate_limit(double hz) {
  std::lock_guard lock(mu_);
  rate_hz_ = hz;
  bucket_ = hz;
  bucket_us_ = now_us();
}

Status Performer::submit(const hoi::v1::SkeletonFrame& frame, std::int64_t receive_us) {
  std::unique_lock lock(mu_);
  if (rate_hz_ > 0) {
    bucket_ = std::min(rate_hz_, bucket_ + rate_hz_ *
                                               static_cast<double>(std::max<std::int64_t>(
                                                   receive_us - bucket_us_, 0)) *
                                               1e-6);
    bucket_us_ = receive_us;
    if (bucket_ < 1.0) {
      counters_->drop_rate_limit.fetch_add(1, std::memory_order_relaxed);
      ++stats_.dropped;
      return Status();
    }
    bucket_ -= 1.0;
  }
  if (has_sequence_ && frame.sequence() <= last_sequence_) {
    counters_->drop_out_of_order.fetch_add(1, std::memory_order_relaxed);
    ++stats_.dropped;
    return Status();
  }
  // Full: the oldest unsolved frame gives way to this one (decode_frame leaves the slot
  // untouched when it refuses the frame, so a bad frame evicts nothing).
  const bool full = count_ == ring_.size();
  Slot* slot = &ring_[full ? head_ : (head_ + count_) % ring_.size()];
  Placement object;
  Status s;
  if (frame.has_source_object_pose()) {
    s = wire::decode_object_pose(frame.source_object_pose(), &object.translation, &object.rotation);
  }
  if (s.ok()) s = wire::decode_frame(frame, skeleton_.num_joints(), &slot->pose);
  if (!s.ok()) {
    counters_->drop_bad_frame.fetch_add(1, std::memory_order_relaxed);
    ++stats_.dropped;
    return s;
  }
  slot->has_source_object = frame.has_source_object_pose();
  slot->capture_from_source = object;
  if (full) {
    (ring_.size() == 1 ? counters_->drop_stale : counters_->drop_frame_queue)
        .fetch_add(1, std::memory_order_relaxed);
    ++stats_.dropped;
    head_ = (head_ + 1) % ring_.size();
  } else {
    ++count_;
  }
  slot->sequence = frame.sequence();
  slot->capture_us = frame.capture_time_us();
  slot->receive_us = receive_us;
  has_sequence_ = true;
  last_sequence_ = frame.sequence();
  ++stats_.frames;
  counters_->frames_in.fetch_add(1, std::memory_order_relaxed);
  if (!scheduled_) {
    scheduled_ = true;
    lock.unlock();
    room_->schedule(shared_from_this());
  }
  return Status();
}

Status Performer::attach(std::uint64_t session) {
  std::lock_guard lock(mu_);
  if (session_ != 0 && session_ != session) {
    return Status(StatusCode::kAlreadyExists,
                  "performer '" + name_ + "' is driven by another live rig");
  }
  session_ = session;
  detached_since_us_ = -1;
  // A new connection numbers its frames afresh; unsolved frames of the old one are dropped
  // so no old-numbered pose follows the PerformerInfo that announces the restart.
  has_sequence_ = false;
  count_ = 0;
  return Status();
}

void Performer::detach(std::uint64_t session, std::int64_t now) {
  std::lock_guard lock(mu_);
  if (session_ != session) return;
  session_ = 0;
  detached_since_us_ = now;
}

std::int64_t Performer::detached_since() const {
  std::lock_guard lock(mu_);
  return detached_since_us_;
}

Performer::Stats Performer::stats() const {
  std::lock_guard lock(mu_);
  Stats s = stats_;
  s.queued = count_;
  return s;
}

void Performer::run() {
  {
    std::lock_guard lock(mu_);
    if (pending_retargeter_) {  // a replaced map: switch between two frames
      retargeter_ = std::move(pending_retargeter_);
      pair_ = std::move(pending_pair_);
    }
    if (count_ == 0) {
      scheduled_ = false;
      return;
    }
    Slot& s = ring_[head_];
    std::swap(work_.pose.local_rotations, s.pose.local_rotations);  // same sizes: no allocation
    work_.pose.root_position = s.pose.root_position;
    work_.sequence = s.sequence;
    work_.capture_us = s.capture_us;
    work_.receive_us = s.receive_us;
    work_.has_source_object = s.has_source_object;
    work_.capture_from_source = s.capture_from_source;
    head_ = (head_ + 1) % ring_.size();
    --count_;
  }
  // Capture frame → the source object's frame: where the frame says the object is, else its
  // configured placement.
  const Placement& cs =
      work_.has_source_object ? work_.capture_from_source : pair_->capture_from_source;
  work_.pose.root_position = cs.rotation.conjugate() * (work_.pose.root_position - cs.translation);
  work_.pose.local_rotations[0] = cs.rotation.conjugate() * work_.pose.local_rotations[0];
  retarget::FrameStats fs;
  const Status st = retargeter_->step(work_.pose, &avatar_, &fs);
  if (!st.ok()) {
    counters_->drop_bad_frame.fetch_add(1, std::memory_order_relaxed);
  } else {
    counters_->frames_solved.fetch_add(1, std::memory_order_relaxed);
    if (!fs.solved) counters_->solve_failed.fetch_add(1, std::memory_order_relaxed);
    counters_->solve_time.observe(fs.solve_us);
  }
  if (st.ok()) {
    // The target object's frame → the room. A source object posed by the frame moved, in its
    // own frame, by configured⁻¹ · posed; the target moves by the same from its placement.
    const Placement rt = work_.has_source_object
                             ? pair_->room_from_target * (pair_->capture_from_source.inverse() * cs)
                             : pair_->room_from_target;
    out_.root_position = rt.rotation * avatar_.root_position + rt.translation;
    for (std::size_t j = 0; j < avatar_.local_rotations.size(); ++j)
      out_.local_rotations[j] = avatar_.local_rotations[j];
    out_.local_rotations[0] = rt.rotation * avatar_.local_rotations[0];
    body::forward_kinematics(skeleton_, out_, &fk_);
    hoi::v1::AvatarPose* pose = envelope_.mutable_pose();
    pose->set_source_sequence(work_.sequence);
    pose->set_capture_time_us(work_.capture_us);
    pose->set_server_receive_time_us(work_.receive_us);
    wire::encode_pose_arrays(out_, pose->mutable_root_position_m(),
                             pose->mutable_local_rotations());
    pose->clear_joint_positions_m();
    for (const Vec3& p : fk_.positions) {
      for (int k = 0; k < 3; ++k) pose->add_joint_positions_m(static_cast<float>(p[k]));
    }
    if (work_.has_source_object) {
      wire::encode_object_pose(rt.translation, rt.rotation, pose->mutable_target_object_pose());
    } else if (pose->has_target_object_pose()) {
      pose->clear_target_object_pose();
    }
    pose->set_contact_roles(fs.contacts);
    pose->set_solved(fs.solved);
    pose->set_solve_time_us(static_cast<float>(fs.solve_us));
    const std::int64_t send = now_us();
    pose->set_server_send_time_us(send);
    counters_->server_latency.observe(static_cast<double>(send - work_.receive_us));
    room_->publish(*this, make_message(envelope_, /*droppable=*/true, /*is_pose=*/true));
    if (vmc_ && room_->vmc().wants(name_)) {
      room_->vmc().send(name_, vmc_->encode(fk_, static_cast<double>(send - created_us_) * 1e-6));
    }
    std::lock_guard lock(mu_);
    ++stats_.solved;
    stats_.last_solve_us = fs.solve_us;
  }
  // One frame per task: if more are queued, go to the back of the pool's queue.
  bool again = false;
  {
    std::lock_guard lock(mu_);
    again = count_ > 0;
    if (!again) scheduled_ = false;
  }
  if (again) room_->schedule(shared_from_this());
}

OutMessagePtr Performer::info(bool active) const {
  const std::shared_ptr<const PairRuntime> pair_rt = pair();
  hoi::v1::Envelope e;
  hoi::v1::PerformerInfo* info = e.mutable_performer_info();
  info->set_performer(name_);
  info->set_pair_id(pair_id_);
  wire::encode_skeleton(skeleton_, joint_map_, info->mutable_skeleton());
  info->set_object_id(pair_rt->config.target_object);
  for (const int j : role_joints_) info->add_role_joints(j);
  info->set_active(active);
  return make_message(e);
}

}  // namespace hoi::srv
