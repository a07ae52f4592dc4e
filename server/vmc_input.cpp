#include "server/vmc_input.h"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>

#include "protocol/codec.h"

namespace hoi::srv {

namespace asio = boost::asio;
using asio::ip::udp;

namespace {
// How long a sender whose performer could not be made waits before the next try.
constexpr std::int64_t kRetryUs = 1'000'000;

// IPv4-mapped IPv6 senders (a dual-stack socket) compare as their IPv4 address.
asio::ip::address plain(const asio::ip::address& a) {
  if (a.is_v6() && a.to_v6().is_v4_mapped())
    return asio::ip::make_address_v4(asio::ip::v4_mapped, a.to_v6());
  return a;
}
}  // namespace

VmcInput::VmcInput(asio::io_context& io, ServerContext* ctx)
    : ctx_(ctx), socket_(asio::make_strand(io)), idle_timer_(socket_.get_executor()) {}

Status VmcInput::open(const VmcInputConfig& config) {
  for (const VmcSourceConfig& sc : config.performers) {
    auto s = std::make_shared<Source>();
    s->config = sc;
    boost::system::error_code ec;
    s->address = plain(asio::ip::make_address(sc.address, ec));
    if (ec) return invalid_argument("inputs.vmc: '" + sc.address + "' is not an IP address");
    sources_.push_back(std::move(s));
  }
  boost::system::error_code ec;
  const auto addr = asio::ip::make_address(config.listen.host, ec);
  if (ec)
    return invalid_argument("inputs.vmc.host: '" + config.listen.host + "' is not an IP address");
  const udp::endpoint ep(addr, config.listen.port);
  socket_.open(ep.protocol(), ec);
  if (!ec) socket_.bind(ep, ec);
  if (ec) {
    return Status(StatusCode::kUnavailable,
                  "cannot bind VMC input " + config.listen.to_string() + ": " + ec.message());
  }
  // A capture app at 60-120 Hz with fingers sends ~5 KB bundles: room for a stalled I/O thread.
  socket_.set_option(asio::socket_base::receive_buffer_size(1 << 20), ec);
  return Status();
}

void VmcInput::start() {
  receive();
  arm_idle_timer();
}

void VmcInput::close() {
  asio::post(socket_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ec;
    self->socket_.close(ec);
    self->idle_timer_.cancel();
    for (const auto& s : self->sources_) {
      if (s->performer) self->ctx_->room->detach_rig(s->performer, s->session);
      s->performer.reset();
    }
  });
}

udp::endpoint VmcInput::local_endpoint() const {
  boost::system::error_code ec;
  return socket_.local_endpoint(ec);
}

void VmcInput::receive() {
  socket_.async_receive_from(
      asio::buffer(buffer_), from_,
      [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
        if (ec == asio::error::operation_aborted || !self->socket_.is_open()) return;
        if (!ec) self->handle(n);
        self->receive();
      });
}

void VmcInput::handle(std::size_t n) {
  Counters& c = *ctx_->counters;
  const asio::ip::address address = plain(from_.address());
  std::shared_ptr<Source> source;
  for (const auto& s : sources_) {
    if (s->address == address && (s->config.port == 0 || s->config.port == from_.port())) {
      source = s;
      break;
    }
  }
  if (!source) {
    c.drop_vmc_unknown_source.fetch_add(1, std::memory_order_relaxed);
    ctx_->warn.warn("vmc_source", "VMC datagram from " + address.to_string() + ":" +
                                      std::to_string(from_.port()) +
                                      " dropped: no inputs.vmc performer has that address");
    return;
  }
  auto sum = decode_vmc_datagram(buffer_.data(), n, &source->state);
  if (!sum.ok()) {
    c.drop_vmc_malformed.fetch_add(1, std::memory_order_relaxed);
    ctx_->warn.warn("vmc_malformed", "VMC datagram from performer '" + source->config.name +
                                         "' dropped: " + sum.status().message());
    return;
  }
  source->last_us = now_us();
  if (sum->frame_end) complete_frame(source);
}

void VmcInput::complete_frame(const std::shared_ptr<Source>& s) {
  if (!s->performer) {
    ctx_->counters->drop_early.fetch_add(1, std::memory_order_relaxed);
    if (!s->attaching && now_us() >= s->retry_after_us) attach(s);
    return;
  }
  vmc_pose(*s->rig, s->state, &s->pose);
  wire::encode_frame(s->pose, &s->frame);
  s->frame.set_sequence(++s->sequence);
  s->frame.set_capture_time_us(s->last_us);
  if (Status st = s->performer->submit(s->frame, s->last_us); !st.ok()) {
    ctx_->warn.warn("bad_vmc_frame",
                    "VMC frame for performer '" + s->config.name + "' refused: " + st.message());
    return;
  }
  ctx_->counters->vmc_frames_in.fetch_add(1, std::memory_order_relaxed);
}

void VmcInput::attach(const std::shared_ptr<Source>& s) {
  auto rig = make_vmc_rig(s->state);
  if (!rig.ok()) {
    ctx_->warn.warn("vmc_rig", "VMC performer '" + s->config.name + "': " + rig.status().message());
    s->retry_after_us = now_us() + kRetryUs;
    return;
  }
  s->attaching = true;
  const std::uint64_t session = ctx_->next_session.fetch_add(1);
  // Making a performer builds its retargeter: on the worker pool, off this strand.
  ctx_->room->run_on_worker([self = shared_from_this(), s, session,
                             rig = std::make_shared<VmcRig>(std::move(*rig))] {
    bool resumed = false;
    auto p =
        self->ctx_->room->attach_rig(s->config.name, rig->skeleton, "unity", "", session, &resumed);
    asio::post(self->socket_.get_executor(), [self, s, session, rig, resumed, p = std::move(p)] {
      s->attaching = false;
      if (!p.ok()) {
        self->ctx_->warn.warn("vmc_attach", "VMC performer '" + s->config.name +
                                                "' not started: " + p.status().message());
        s->retry_after_us = now_us() + kRetryUs;
        return;
      }
      if (!self->socket_.is_open()) {  // closed meanwhile
        self->ctx_->room->detach_rig(*p, session);
        return;
      }
      s->performer = *p;
      s->session = session;
      s->rig = *rig;
      s->pose = body::Pose::rest(rig->skeleton);
      s->sequence = 0;
      spdlog::info("VMC performer '{}' {} on pair '{}' ({} bones)", s->config.name,
                   resumed ? "resumed" : "started", (*p)->pair_id(), rig->bones.size());
    });
  });
}

void VmcInput::arm_idle_timer() {
  idle_timer_.expires_after(std::chrono::milliseconds(250));
  idle_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
    if (ec || !self->socket_.is_open()) return;
    const auto idle_us =
        static_cast<std::int64_t>(self->ctx_->config->get()->limits.idle_timeout_s * 1e6);
    const std::int64_t now = now_us();
    for (const auto& s : self->sources_) {
      if (!s->performer || now - s->last_us < idle_us) continue;
      spdlog::info("VMC performer '{}' detached (silent for {:.1f} s)", s->config.name,
                   static_cast<double>(now - s->last_us) * 1e-6);
      self->ctx_->room->detach_rig(s->performer, s->session);
      s->performer.reset();
      s->rig.reset();
      s->state = VmcState{};  // a sender that comes back may bring another avatar
    }
    self->arm_idle_timer();
  });
}

}  // namespace hoi::srv
