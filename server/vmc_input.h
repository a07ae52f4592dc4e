#pragma once
/// \file
/// VMC input (inputs.vmc in room.yaml): a UDP listener for VMC performer streams — phone and
/// webcam capture apps, VSeeFace, Warudo, VirtualMotionCapture — that turns each configured
/// sender into a performer, as a rig's Hello would (Room::attach_rig: the pair named for it in
/// `performers`, else the room's only pair).
///
/// VMC has no authentication: a datagram is accepted only from the address (and, if given, the
/// source port) of an inputs.vmc performer; the rest are dropped and counted
/// (hoi_drops_total{reason="vmc_unknown_source"}), as are malformed ones ("vmc_malformed"). A
/// sender's first complete frame (server/vmc_decoder.h) fixes its skeleton, built on the worker
/// pool like any performer; frames before it exists are dropped ("early"). A sender silent for
/// limits.idle_timeout_s detaches (its performer lingers as a rig's does); when it comes back
/// its skeleton is built afresh, so a changed avatar takes effect then.
///
/// Thread safety: every handler runs on the listener's strand; open() before start().

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <memory>
#include <optional>
#include <vector>

#include "server/context.h"
#include "server/vmc_decoder.h"

namespace hoi::srv {

class VmcInput : public std::enable_shared_from_this<VmcInput> {
 public:
  VmcInput(boost::asio::io_context& io, ServerContext* ctx);
  /// Binds config.listen; the error names the endpoint.
  Status open(const VmcInputConfig& config);
  void start();
  void close();
  boost::asio::ip::udp::endpoint local_endpoint() const;

 private:
  struct Source {
    VmcSourceConfig config;
    boost::asio::ip::address address;
    VmcState state;
    std::optional<VmcRig> rig;  // set with the performer
    std::shared_ptr<Performer> performer;
    std::uint64_t session = 0;
    bool attaching = false;
    std::int64_t retry_after_us = 0;  // after a refused attach
    std::int64_t last_us = 0;         // last accepted datagram
    std::uint64_t sequence = 0;
    // Stored here to prevent allocations in every frame.
    body::Pose pose;
    hoi::v1::SkeletonFrame frame;
  };

  void receive();
  void handle(std::size_t n);
  void complete_frame(const std::shared_ptr<Source>& source);
  void attach(const std::shared_ptr<Source>& source);
  void arm_idle_timer();

  ServerContext* ctx_;
  boost::asio::ip::udp::socket socket_;
  boost::asio::steady_timer idle_timer_;
  boost::asio::ip::udp::endpoint from_;
  std::array<char, 65536> buffer_{};
  std::vector<std::shared_ptr<Source>> sources_;
};

}  // namespace hoi::srv
