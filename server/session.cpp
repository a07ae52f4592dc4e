#include "server/session.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/post.hpp>

#include "protocol/codec.h"

namespace hoi::srv {

namespace asio = boost::asio;
using hoi::v1::Error;

namespace {
// Client-chosen text for the log: printable ASCII only (no log injection).
std::string printable(const std::string& text) {
  std::string out = text;
  for (char& c : out) {
    if (c < 0x20 || c > 0x7e) c = '?';
  }
  return out;
}
}  // namespace

Session::Session(ServerContext* ctx, Accept accept, std::string peer,
                 const asio::any_io_executor& strand, const char* transport)
    : ctx_(ctx),
      strand_(strand),
      peer_(std::move(peer)),
      transport_(transport),
      accept_(accept),
      id_(ctx->next_session.fetch_add(1)),
      max_poses_(static_cast<std::size_t>(ctx->config->get()->limits.subscriber_queue)),
      idle_timer_(strand),
      close_timer_(strand),
      last_read_us_(now_us()) {
  batch_.reserve(64);
  arena_block_.reset(new char[kArenaBlockBytes]);
  google::protobuf::ArenaOptions options;
  options.initial_block = arena_block_.get();
  options.initial_block_size = kArenaBlockBytes;
  arena_ = std::make_unique<google::protobuf::Arena>(options);
}

Session::~Session() = default;

std::pair<std::size_t, std::size_t> Session::queued() const {
  std::lock_guard lock(qmu_);
  return {queue_.size(), queued_bytes_};
}

void Session::start(bool refuse) {
  ctx_->counters->connections_opened.fetch_add(1, std::memory_order_relaxed);
  ctx_->add_session(id_, shared_from_this());
  registered_ = true;
  if (refuse) {  // counted by the listener
    ctx_->warn.warn("refused",
                    fmt::format("{} connection from {} refused: listener at its connection limit "
                                "(limits.max_connections or max_connections_per_address)",
                                transport_, peer_));
    send_error(Error::RESOURCE_EXHAUSTED, "the daemon is at its connection limit", true);
    return;
  }
  if (ctx_->stopping.load()) {
    send_error(Error::UNAVAILABLE, "the daemon is shutting down", true);
    return;
  }
  arm_idle_timer();
  start_reading();
}

void Session::notify_shutdown() {
  asio::post(strand_, [self = shared_from_this()] {
    if (self->state_ == State::kClosing || self->state_ == State::kClosed) return;
    self->send_error(Error::UNAVAILABLE, "the daemon is shutting down", true);
  });
}

bool Session::wants(std::string_view performer) const {
  if (all_performers_) return true;
  return filter_.find(performer) != filter_.end();
}

void Session::deliver(const OutMessagePtr& message) {
  bool start = false;
  {
    std::lock_guard lock(qmu_);
    if (closed_ || close_after_write_ || overflowed_) return;
    if (message->droppable) {
      if (queued_poses_ >= max_poses_) {
        // Drop the oldest droppable message: a slow subscriber sees gaps, never stalls others.
        auto it = std::find_if(queue_.begin(), queue_.end(),
                               [](const OutMessagePtr& m) { return m->droppable; });
        if (it != queue_.end()) {
          if ((*it)->is_pose)
            ctx_->counters->drop_subscriber_queue.fetch_add(1, std::memory_order_relaxed);
          queued_bytes_ -= (*it)->bytes.size();
          queue_.erase(it);
          --queued_poses_;
        }
      }
      ++queued_poses_;
    } else if (queued_bytes_ + message->bytes.size() > kMaxQueuedBytes) {
      // Messages that are never dropped (PerformerInfo, Welcome, fatal Errors) piling up
      // behind a peer that does not read (or floods Subscribes): the connection goes.
      overflowed_ = true;
      queue_.clear();
      queued_bytes_ = 0;
      queued_poses_ = 0;
      asio::post(strand_, [self = shared_from_this()] { self->on_overflow(); });
      return;
    }
    queued_bytes_ += message->bytes.size();
    queue_.push_back(message);
    if (!writing_) {
      writing_ = true;
      start = true;
    }
  }
  if (start) asio::post(strand_, [self = shared_from_this()] { self->pump(); });
}

void Session::on_overflow() {
  ctx_->counters->queue_overflows.fetch_add(1, std::memory_order_relaxed);
  ctx_->warn.warn(
      "queue_overflow",
      fmt::format("{} {} (session {}): over {} MiB queued for a peer that does not read; "
                  "closing",
                  transport_, peer_, id_, kMaxQueuedBytes >> 20));
  finish();
}

// On the strand: takes everything queued into one batch (one syscall on TCP) and writes it
// outside the queue lock, so workers delivering to this session never wait on a syscall.
void Session::pump() {
  bool close = false;
  {
    std::lock_guard lock(qmu_);
    if (closed_) {
      writing_ = false;
      return;
    }
    if (queue_.empty()) {
      writing_ = false;
      close = close_after_write_;
    } else {
      // batch_ is empty here (on_written cleared it); swapping hands the queue over and
      // leaves queue_ the batch's old storage, so neither vector allocates once warm.
      batch_.clear();
      batch_.swap(queue_);
      queued_poses_ = 0;
      queued_bytes_ = 0;
    }
  }
  if (close) {
    finish();
    return;
  }
  // batch_ is touched only here and in the transport until on_written(): writing_ stays set.
  if (!batch_.empty()) write(batch_);
}

void Session::on_written(bool ok) {
  batch_.clear();
  if (!ok) {
    on_transport_closed();
    return;
  }
  pump();
}

void Session::send(const OutMessagePtr& message) { deliver(message); }

void Session::send_error(Error::Code code, const std::string& message, bool fatal) {
  if (state_ == State::kClosing || state_ == State::kClosed) return;  // already on its way out
  hoi::v1::Envelope e;
  Error* err = e.mutable_error();
  err->set_code(code);
  err->set_message(message);
  err->set_fatal(fatal);
  deliver(make_message(e, /*droppable=*/!fatal));
  if (fatal) {
    bool start = false;
    {
      std::lock_guard lock(qmu_);
      close_after_write_ = true;
      if (!writing_) {
        writing_ = true;
        start = true;
      }
    }
    if (start) asio::post(strand_, [self = shared_from_this()] { self->pump(); });
    state_ = State::kClosing;
    // A peer that never reads must not keep us: close within 2 s regardless.
    close_timer_.expires_after(std::chrono::seconds(2));
    close_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (!ec) self->finish();
    });
  }
}

void Session::fail(Error::Code code, const std::string& message, bool fatal) {
  // Every protocol violation is counted here, whoever detects it.
  if (code == Error::BAD_MESSAGE)
    ctx_->counters->bad_messages.fetch_add(1, std::memory_order_relaxed);
  ctx_->warn.warn("bad_input",
                  fmt::format("{} {} (session {}): {}", transport_, peer_, id_, message));
  send_error(code, message, fatal);
}

void Session::arm_idle_timer() {
  const double idle_s = ctx_->config->get()->limits.idle_timeout_s;
  const auto period = std::chrono::microseconds(
      std::max<std::int64_t>(static_cast<std::int64_t>(idle_s * 1e6 / 4), 20000));
  idle_timer_.expires_after(period);
  idle_timer_.async_wait([self = shared_from_this(), idle_s](const boost::system::error_code& ec) {
    if (ec || self->state_ == State::kClosing || self->state_ == State::kClosed) return;
    if (static_cast<double>(now_us() - self->last_read_us_) > idle_s * 1e6) {
      self->ctx_->counters->idle_timeouts.fetch_add(1, std::memory_order_relaxed);
      spdlog::info("{} {} (session {}) idle for {:.1f} s: closing", self->transport_, self->peer_,
                   self->id_, idle_s);
      self->send_error(Error::UNAVAILABLE,
                       "idle timeout (send a Heartbeat at least every limits.idle_timeout_s)",
                       true);
      return;
    }
    self->arm_idle_timer();
  });
}

bool Session::on_message(std::string_view bytes) {
  if (state_ == State::kClosing || state_ == State::kClosed) return false;
  last_read_us_ = now_us();
  // Parsed on an arena reset per message: no heap allocation per frame (a plain reused
  // Envelope would free and re-allocate its oneof body every time).
  arena_->Reset();
  hoi::v1::Envelope& in_ = *google::protobuf::Arena::CreateMessage<hoi::v1::Envelope>(arena_.get());
  if (!in_.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    fail(Error::BAD_MESSAGE, "undecodable Envelope", true);
    return false;
  }
  switch (in_.body_case()) {
    case hoi::v1::Envelope::kHello:
      if (state_ != State::kHello) {
        fail(Error::BAD_MESSAGE, "a second Hello on one connection", true);
        return false;
      }
      handle_hello(in_.hello());
      break;
    case hoi::v1::Envelope::kFrame: {
      if (state_ == State::kAttaching) {
        // Sent before the Welcome: there is no performer to take it yet.
        ctx_->counters->drop_early.fetch_add(1, std::memory_order_relaxed);
        break;
      }
      if (state_ != State::kRig) {
        fail(Error::BAD_MESSAGE, "SkeletonFrame before a rig Hello", true);
        return false;
      }
      if (Status s = performer_->submit(in_.frame(), last_read_us_); !s.ok()) {
        fail(Error::INVALID_ARGUMENT,
             "frame " + std::to_string(in_.frame().sequence()) + " refused: " + s.message(), false);
      }
      break;
    }
    case hoi::v1::Envelope::kSubscribe:
      if (state_ != State::kAwaitSubscribe && state_ != State::kSubscriber) {
        fail(Error::BAD_MESSAGE, "Subscribe before a subscriber Hello", true);
        return false;
      }
      handle_subscribe(in_.subscribe());
      break;
    case hoi::v1::Envelope::kHeartbeat: {
      if (state_ == State::kHello) {
        fail(Error::BAD_MESSAGE, "the first message must be a Hello", true);
        return false;
      }
      hoi::v1::Envelope e;
      e.mutable_heartbeat()->set_time_us(now_us());
      send(make_message(e, /*droppable=*/true));
      break;
    }
    default:
      fail(Error::BAD_MESSAGE, "unexpected message from a client", true);
      return false;
  }
  return state_ != State::kClosing && state_ != State::kClosed;
}

void Session::handle_hello(const hoi::v1::Hello& hello) {
  if (Status s = wire::check_version(hello); !s.ok()) {
    ctx_->counters->version_mismatches.fetch_add(1, std::memory_order_relaxed);
    fail(Error::UNSUPPORTED_VERSION, s.message(), true);
    return;
  }
  if (hello.client_name().size() > 64) {
    fail(Error::INVALID_ARGUMENT, "client_name is longer than 64 characters", true);
    return;
  }
  if (!hello.pair_id().empty() && !wire::valid_name(hello.pair_id())) {
    fail(Error::INVALID_ARGUMENT, "Hello.pair_id must be 1-64 characters of [A-Za-z0-9_.-]", true);
    return;
  }
  const bool rig = hello.role() == hoi::v1::ROLE_RIG;
  const bool sub = hello.role() == hoi::v1::ROLE_SUBSCRIBER;
  if (!rig && !sub) {
    fail(Error::BAD_MESSAGE, "Hello.role must be ROLE_RIG or ROLE_SUBSCRIBER", true);
    return;
  }
  if ((rig && accept_ == Accept::kSubscriber) || (sub && accept_ == Accept::kRig)) {
    fail(Error::BAD_MESSAGE,
         std::string("this endpoint serves ") + (accept_ == Accept::kRig ? "rigs" : "subscribers") +
             " only",
         true);
    return;
  }
  if (const std::string& want = rig ? ctx_->rig_token : ctx_->subscriber_token;
      !want.empty() && !token_equal(hello.auth_token(), want)) {
    ctx_->counters->auth_failures.fetch_add(1, std::memory_order_relaxed);
    ctx_->warn.warn("stream_auth", std::string("a ") + (rig ? "rig" : "subscriber") +
                                       " Hello without the room's token from " + peer_);
    send_error(
        Error::UNAUTHENTICATED,
        std::string("Hello.auth_token is missing or wrong for a ") + (rig ? "rig" : "subscriber"),
        true);
    return;
  }
  if (rig) {
    if (!wire::valid_name(hello.performer())) {
      fail(Error::INVALID_ARGUMENT, "Hello.performer must be 1-64 characters of [A-Za-z0-9_.-]",
           true);
      return;
    }
    auto skeleton = wire::decode_skeleton(hello.skeleton());
    if (!skeleton.ok()) {
      fail(Error::INVALID_ARGUMENT, "Hello.skeleton: " + skeleton.status().message(), true);
      return;
    }
    // Creating a performer builds its retargeter (about 1 ms): done on the worker pool, so
    // this connection's strand and the room's lock never wait for it.
    state_ = State::kAttaching;
    auto self = shared_from_this();
    ctx_->room->run_on_worker([self, name = hello.performer(),
                               skeleton = std::move(skeleton).value(),
                               joint_map = hello.skeleton().joint_map(), pair = hello.pair_id(),
                               client = printable(hello.client_name())]() mutable {
      auto resumed = std::make_shared<bool>(false);
      auto performer =
          self->ctx_->room->attach_rig(name, skeleton, joint_map, pair, self->id_, resumed.get());
      boost::asio::post(self->strand_,
                        [self, performer = std::move(performer), resumed, client]() mutable {
                          self->finish_attach(std::move(performer), *resumed, client);
                        });
    });
    return;
  }
  state_ = State::kAwaitSubscribe;
  send(make_message(welcome()));
}

hoi::v1::Envelope Session::welcome() const {
  hoi::v1::Envelope e;
  hoi::v1::Welcome* w = e.mutable_welcome();
  w->mutable_version()->set_major(wire::kProtocolMajor);
  w->mutable_version()->set_minor(wire::kProtocolMinor);
  w->set_room(ctx_->room->id());
  w->set_server_time_us(now_us());
  return e;
}

void Session::finish_attach(Result<std::shared_ptr<Performer>> performer, bool resumed,
                            const std::string& client) {
  if (state_ != State::kAttaching) {
    // The connection closed meanwhile: let the performer linger as after any disconnect.
    if (performer.ok()) ctx_->room->detach_rig(*performer, id_);
    return;
  }
  if (!performer.ok()) {
    const StatusCode c = performer.status().code();
    const Error::Code code = c == StatusCode::kNotFound            ? Error::NOT_FOUND
                             : c == StatusCode::kAlreadyExists     ? Error::ALREADY_EXISTS
                             : c == StatusCode::kResourceExhausted ? Error::RESOURCE_EXHAUSTED
                                                                   : Error::INVALID_ARGUMENT;
    fail(code, performer.status().message(), true);
    return;
  }
  performer_ = *performer;
  token_ = ctx_->room->issue_token(performer_);
  has_token_ = true;
  hoi::v1::Envelope e = welcome();
  hoi::v1::Welcome* w = e.mutable_welcome();
  w->set_session_token(token_.data(), token_.size());
  w->set_pair_id(performer_->pair_id());
  w->set_udp_port(ctx_->udp_port);
  w->set_resumed(resumed);
  state_ = State::kRig;
  send(make_message(e));
  spdlog::info("rig {} over {} (session {}, '{}'): performer '{}' on pair '{}'{}, {} joints", peer_,
               transport_, id_, client, performer_->name(), performer_->pair_id(),
               resumed ? " (resumed)" : "", performer_->skeleton().num_joints());
}

void Session::handle_subscribe(const hoi::v1::Subscribe& subscribe) {
  if (!subscribe.room().empty() && subscribe.room() != ctx_->room->id()) {
    fail(Error::NOT_FOUND,
         "room '" + subscribe.room() + "' is not served here (this is '" + ctx_->room->id() + "')",
         false);
    return;
  }
  if (sink_added_) ctx_->room->remove_sink(this);
  filter_.clear();
  for (const std::string& p : subscribe.performers()) filter_.insert(p);
  all_performers_ = filter_.empty();
  state_ = State::kSubscriber;
  sink_added_ = true;
  ctx_->room->add_sink(std::static_pointer_cast<PoseSink>(shared_from_this()));
  spdlog::info("subscriber {} over {} (session {}): {}", peer_, transport_, id_,
               all_performers_ ? std::string("all performers")
                               : fmt::format("{} performer(s)", filter_.size()));
}

void Session::on_transport_closed() { finish(); }

void Session::finish() {
  if (state_ == State::kClosed) return;
  auto self = shared_from_this();
  const bool was_rig = performer_ != nullptr;
  const bool was_sub = sink_added_;
  state_ = State::kClosed;
  {
    std::lock_guard lock(qmu_);
    closed_ = true;
    queue_.clear();
  }
  idle_timer_.cancel();
  close_timer_.cancel();
  close_transport();
  if (performer_) ctx_->room->detach_rig(performer_, id_);
  if (has_token_) ctx_->room->revoke_token(token_);
  if (sink_added_) ctx_->room->remove_sink(this);
  sink_added_ = false;
  // The connection's slot frees at its close, not when the last handler lets go of the
  // session; counted after, so a close that has been counted has freed its slot.
  slot_.reset();
  ctx_->counters->connections_closed.fetch_add(1, std::memory_order_relaxed);
  if (was_rig) {
    spdlog::info("rig {} (session {}) closed; performer '{}' waits {:.0f} s for it", peer_, id_,
                 performer_->name(), ctx_->config->get()->limits.performer_linger_s);
  } else if (was_sub) {
    spdlog::info("subscriber {} (session {}) closed", peer_, id_);
  } else {
    spdlog::debug("{} {} (session {}) closed", transport_, peer_, id_);
  }
  performer_.reset();
  if (registered_) ctx_->remove_session(id_);
  registered_ = false;
}

}  // namespace hoi::srv
