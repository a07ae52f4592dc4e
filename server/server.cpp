#include "server/server.h"

#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/ssl/context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <fstream>
#include <thread>

#include "server/admin.h"
#include "server/http_session.h"
#include "server/listeners.h"
#include "server/placement_store.h"
#include "server/prometheus.h"
#include "server/registry.h"
#include "server/tcp_session.h"
#include "server/vmc_input.h"
#include "server/web_routes.h"

namespace hoi::srv {

namespace asio = boost::asio;

Status setup_logging(const LogConfig& log) {
  try {
    std::vector<spdlog::sink_ptr> sinks;
    sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
    if (!log.file.empty()) {
      sinks.push_back(std::make_shared<spdlog::sinks::rotating_file_sink_mt>(
          log.file, log.max_file_bytes, static_cast<std::size_t>(log.max_files)));
    }
    auto logger = std::make_shared<spdlog::logger>("hoi", sinks.begin(), sinks.end());
    logger->set_level(spdlog::level::from_str(log.level));
    logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
    logger->flush_on(spdlog::level::info);
    spdlog::set_default_logger(logger);
  } catch (const spdlog::spdlog_ex& e) {
    return Status(StatusCode::kUnavailable, std::string("cannot set up logging: ") + e.what());
  }
  return Status();
}

namespace {

/// Says at start who may do what, without ever printing a token.
void log_access_policy(const RoomConfig& c) {
  for (auto [role, file] : {std::pair{"rigs", &c.auth.rig_token_file},
                            std::pair{"subscribers", &c.auth.subscriber_token_file}}) {
    if (file->empty()) {
      spdlog::warn("{} need no token (auth.{}_token_file unset){}", role,
                   role[0] == 'r' ? "rig" : "subscriber",
                   c.auth.allow_open
                       ? " and auth.allow_open is set: anyone who reaches the port may connect"
                       : ": acceptable on loopback only");
    } else {
      spdlog::info("{} authenticate with the token in {}", role, *file);
    }
  }
}

}  // namespace

struct Server::Impl {
  // The startup config; the live one (what ReloadConfig swaps) is `live`.
  RoomConfig config;
  LiveConfig live;
  ServerOptions options;
  Counters counters;
  asio::thread_pool workers;
  Room room;
  ServerContext ctx;
  // Before io: destroyed after every handler that may reach them.
  std::unique_ptr<Registry> registry;
  std::unique_ptr<PlacementStore> placements;
  std::unique_ptr<AdminService> admin;
  std::unique_ptr<JobRunner> jobs;
  std::unique_ptr<asio::ssl::context> tls;
  asio::io_context io;
  // Signals, timers and shutdown run on one strand (several I/O threads may run io).
  asio::strand<asio::io_context::executor_type> strand{asio::make_strand(io)};
  asio::signal_set signals{strand};
  asio::steady_timer sweep_timer{strand};
  asio::steady_timer drain_timer{strand};
  std::shared_ptr<TcpListener> ingest_tcp, subscribe_tcp, http;
  std::shared_ptr<UdpIngest> ingest_udp;
  std::shared_ptr<VmcInput> vmc_input;
  // Every route of the HTTP port (filled before the listeners open).
  HttpRouter router;
  std::unique_ptr<WebRoutes> web;
  std::atomic<bool> ready{false};
  int loaded_pairs = 0;
  std::int64_t started_us = now_us();

  Impl(RoomConfig c, ServerOptions o)
      : config(std::move(c)),
        live(config),
        options(std::move(o)),
        workers(static_cast<std::size_t>(config.worker_threads > 0
                                             ? config.worker_threads
                                             : std::max(1u, std::thread::hardware_concurrency()))),
        room(&live, &counters, &workers) {
    ctx.config = &live;
    ctx.room = &room;
    ctx.counters = &counters;
  }

  // The HTTP port's route table: health, metrics, the admin RPC, the viewer and its API.
  void add_http_routes(const RoomConfig& c) {
    using Match = HttpRouter::Match;
    namespace http = boost::beast::http;
    router.get(Match::kExact, "/healthz", [](const HttpRequest&) {
      return make_response(http::status::ok, "ok\n", "text/plain");
    });
    router.get(Match::kExact, "/readyz", [this](const HttpRequest&) {
      const bool up = ready.load() && loaded_pairs > 0;
      return make_response(up ? http::status::ok : http::status::service_unavailable,
                           up ? "ready\n" : "not ready\n", "text/plain");
    });
    router.get(Match::kExact, "/metrics", [this](const HttpRequest&) {
      return make_response(http::status::ok, metrics_text(), "text/plain; version=0.0.4");
    });
    router.get(Match::kExact, "/v1/stream", [](const HttpRequest&) {
      HttpResponse r = make_response(
          http::status::upgrade_required,
          "/v1/stream is a WebSocket endpoint (send Upgrade: websocket)\n", "text/plain");
      r.set(http::field::upgrade, "websocket");
      return r;
    });
    admin->add_routes(&router);
    if (c.http.enabled) {
      // Files are read here, once: no request reads the disk on an I/O strand.
      web = std::make_unique<WebRoutes>(&live, c.web_root.empty() ? default_web_root() : c.web_root,
                                        &room);
      web->add_routes(&router);
    }
  }

  std::string metrics_text() {
    std::string out = prometheus_metrics(counters, room, started_us);
    append_job_metrics(&out, jobs->counts());
    std::size_t messages = 0, bytes = 0;
    ctx.for_each_session([&](const std::shared_ptr<Session>& s) {
      const auto [n, b] = s->queued();
      messages += n;
      bytes += b;
    });
    std::size_t frames = 0;
    for (const auto& p : room.performers()) frames += p.stats.queued;
    append_queue_metrics(&out, messages, bytes, frames);
    return out;
  }

  void arm_sweep() {
    sweep_timer.expires_after(std::chrono::milliseconds(250));
    sweep_timer.async_wait([this](const boost::system::error_code& ec) {
      if (ec || ctx.stopping.load()) return;
      room.sweep(now_us());
      arm_sweep();
    });
  }

  void wait_signals() {
    signals.async_wait([this](const boost::system::error_code& ec, int sig) {
      if (ec) return;
      if (sig == SIGHUP) {
        spdlog::info("SIGHUP: reopening logs");
        if (Status s = setup_logging(live.get()->log); !s.ok()) {
          spdlog::error("{}", s.message());
        } else {
          spdlog::info("logs reopened");
        }
        wait_signals();
        return;
      }
      spdlog::info("signal {}: shutting down", sig);
      begin_shutdown();
    });
  }

  void begin_shutdown() {
    if (ctx.stopping.exchange(true)) return;
    for (auto* l : {&ingest_tcp, &subscribe_tcp, &http}) {
      if (*l) (*l)->close();
    }
    if (ingest_udp) ingest_udp->close();
    if (vmc_input) vmc_input->close();
    sweep_timer.cancel();
    signals.cancel();
    const std::size_t open_sessions = ctx.session_count();
    spdlog::info("closing {} session(s)", open_sessions);
    ctx.for_each_session([](const std::shared_ptr<Session>& s) { s->notify_shutdown(); });
    // Sessions close once their last message is written; a stuck peer gets 3 s.
    drain_timer.expires_after(std::chrono::seconds(3));
    drain_timer.async_wait([this](const boost::system::error_code& ec) {
      if (!ec)
        spdlog::warn("{} session(s) did not close in time; stopping anyway", ctx.session_count());
      io.stop();
    });
    if (open_sessions == 0) drain_timer.cancel();
  }
};

Server::Server(RoomConfig config, ServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(options))) {}

Server::~Server() = default;

void Server::stop() {
  asio::post(impl_->strand, [this] { impl_->begin_shutdown(); });
}

int Server::run() {
  Impl& m = *impl_;
  const RoomConfig& c = m.config;
  // Object placements stored over the admin RPC (the AR viewer's) win over room.yaml's, so
  // they are laid over the config before any pair is loaded at its object.
  m.placements = std::make_unique<PlacementStore>(c.store);
  if (Status s = m.placements->load(); !s.ok()) {
    spdlog::error("{}", s.message());
  } else if (!m.placements->all().empty()) {
    for (const std::string& id : apply_stored_placements(m.placements->all(), &m.config)) {
      spdlog::warn("store: a placement is stored for object '{}', which the room does not have",
                   id);
    }
    for (const ObjectConfig& o : c.objects) {
      if (!o.config_room_from_object) continue;
      spdlog::info("object '{}' at its stored placement ({:.3f}, {:.3f}, {:.3f}) m, yaw {:.1f} deg",
                   o.id, o.room_from_object.position.x(), o.room_from_object.position.y(),
                   o.room_from_object.position.z(), o.room_from_object.yaw_deg);
    }
    m.live.publish(m.config);
  }
  m.loaded_pairs = m.room.load_pairs();
  if (m.loaded_pairs < static_cast<int>(c.pairs.size())) {
    spdlog::warn("{} of {} pairs loaded; serving those", m.loaded_pairs, c.pairs.size());
  }
  ServerContext* ctx = &m.ctx;
  log_access_policy(c);
  if (!c.tls.cert_file.empty()) {
    try {
      m.tls = std::make_unique<asio::ssl::context>(asio::ssl::context::tls_server);
      m.tls->set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                         asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 |
                         asio::ssl::context::no_tlsv1_1 | asio::ssl::context::single_dh_use);
      m.tls->use_certificate_chain_file(c.tls.cert_file);
      m.tls->use_private_key_file(c.tls.key_file, asio::ssl::context::pem);
    } catch (const boost::system::system_error& e) {
      spdlog::critical("tls: cannot load {} / {}: {}", c.tls.cert_file, c.tls.key_file,
                       e.code().message());
      return 2;
    }
    m.ctx.tls = m.tls.get();
    std::string which;
    for (const auto& l : c.tls.listeners) which += (which.empty() ? "" : ", ") + l;
    spdlog::info("TLS on {} (certificate {})", which, c.tls.cert_file);
  }
  for (auto [file, out] : {std::pair{&c.auth.rig_token_file, &m.ctx.rig_token},
                           std::pair{&c.auth.subscriber_token_file, &m.ctx.subscriber_token}}) {
    if (file->empty()) continue;
    auto t = read_token_file(*file);
    if (!t.ok()) {
      spdlog::critical("{}", t.status().message());
      return 2;
    }
    *out = *t;
  }
  // The store: pairs registered over the admin RPC come back after a restart.
  m.registry = std::make_unique<Registry>(c.store);
  std::string created;
  auto token = load_admin_token(c.auth.admin_token_file, c.store, &created);
  if (!token.ok()) {
    spdlog::critical("{}", token.status().message());
    return 2;
  }
  if (!created.empty()) spdlog::info("admin token created in {} (mode 0600)", created);
  m.admin = std::make_unique<AdminService>(ctx, m.registry.get(), m.placements.get(), *token,
                                           m.options.config_path);
  m.loaded_pairs += m.admin->pairs().restore();
  m.jobs = std::make_unique<JobRunner>(
      c.jobs, m.options.preprocess, c.store + "/jobs",
      [&m](const hoi::v1::RegisterPairRequest& req, const std::string& map) {
        return m.admin->pairs().install(req, map);
      });
  m.admin->set_jobs(m.jobs.get());
  m.add_http_routes(c);
  std::vector<std::pair<std::string, std::string>> bound;
  auto tcp_listener = [&](const Endpoint& e, const char* role,
                          Accept accept) -> Result<std::shared_ptr<TcpListener>> {
    if (!e.enabled) return std::shared_ptr<TcpListener>();
    const bool tls = c.tls.on(role);
    auto l = std::make_shared<TcpListener>(
        m.io, ctx,
        [ctx, accept, tls](asio::ip::tcp::socket socket, bool over,
                           std::unique_ptr<ConnectionSlot> slot) {
          auto run = [&](auto session) {
            session->adopt_slot(std::move(slot));
            asio::dispatch(session->strand(), [session, over] { session->open(over); });
          };
          if (tls) {
            run(std::make_shared<TlsTcpSession>(ctx, accept, std::move(socket)));
          } else {
            run(std::make_shared<TcpSession>(ctx, accept, std::move(socket)));
          }
        });
    HOI_RETURN_IF_ERROR(l->open(e));
    const auto ep = l->local_endpoint();
    bound.emplace_back(role, Endpoint{true, ep.address().to_string(), ep.port()}.to_string());
    return l;
  };
  // Bind everything before serving anything: a port in use fails the start.
  auto fail = [](const Status& s) {
    spdlog::critical("{}", s.message());
    return 1;
  };
  {
    auto r = tcp_listener(c.ingest_tcp, "ingest_tcp", Accept::kRig);
    if (!r.ok()) return fail(r.status());
    m.ingest_tcp = *r;
  }
  if (c.ingest_udp.enabled) {
    m.ingest_udp = std::make_shared<UdpIngest>(m.io, ctx);
    if (Status s = m.ingest_udp->open(c.ingest_udp); !s.ok()) return fail(s);
    const auto ep = m.ingest_udp->local_endpoint();
    m.ctx.udp_port = ep.port();
    bound.emplace_back("ingest_udp",
                       Endpoint{true, ep.address().to_string(), ep.port()}.to_string());
  }
  if (c.vmc_input.listen.enabled) {
    m.vmc_input = std::make_shared<VmcInput>(m.io, ctx);
    if (Status s = m.vmc_input->open(c.vmc_input); !s.ok()) return fail(s);
    const auto ep = m.vmc_input->local_endpoint();
    bound.emplace_back("ingest_vmc",
                       Endpoint{true, ep.address().to_string(), ep.port()}.to_string());
  }
  {
    auto r = tcp_listener(c.subscribe_tcp, "subscribe_tcp", Accept::kSubscriber);
    if (!r.ok()) return fail(r.status());
    m.subscribe_tcp = *r;
  }
  if (c.http.enabled) {
    const HttpRouter* router = &m.router;
    m.http = std::make_shared<TcpListener>(
        m.io, ctx,
        [ctx, router, https = c.tls.on("http")](asio::ip::tcp::socket socket, bool over,
                                                std::unique_ptr<ConnectionSlot> slot) {
          if (over) return;  // counted by the listener; the socket closes here
          auto run = [&](auto s) {
            s->adopt_slot(std::move(slot));
            s->start();  // its first operation is async, on its own strand
          };
          if (https) {
            run(std::make_shared<HttpsSession>(ctx, router, std::move(socket)));
          } else {
            run(std::make_shared<HttpSession>(ctx, router, std::move(socket)));
          }
        });
    if (Status s = m.http->open(c.http); !s.ok()) return fail(s);
    const auto ep = m.http->local_endpoint();
    bound.emplace_back("http", Endpoint{true, ep.address().to_string(), ep.port()}.to_string());
  }
  for (auto* l : {&m.ingest_tcp, &m.subscribe_tcp, &m.http}) {
    if (*l) (*l)->start();
  }
  if (m.ingest_udp) m.ingest_udp->start();
  if (m.vmc_input) m.vmc_input->start();
  // Set before anything can stop: remove_session() calls it once stopping.
  m.ctx.on_all_closed = [&m] { asio::post(m.strand, [&m] { m.drain_timer.cancel(); }); };
  m.signals.add(SIGINT);
  m.signals.add(SIGTERM);
  m.signals.add(SIGHUP);
  m.wait_signals();
  m.arm_sweep();
  for (const auto& [role, ep] : bound) spdlog::info("listening: {} {}", role, ep);
  spdlog::info("room '{}' serving {} pair(s) with {} I/O and {} worker thread(s)", c.room,
               m.loaded_pairs, c.io_threads,
               c.worker_threads > 0 ? c.worker_threads
                                    : static_cast<int>(std::thread::hardware_concurrency()));
  if (!m.options.ready_file.empty()) {
    const std::string tmp = m.options.ready_file + ".tmp";
    {
      std::ofstream out(tmp);
      for (const auto& [role, ep] : bound) out << role << " " << ep << "\n";
      if (!out) return fail(Status(StatusCode::kUnavailable, "cannot write the ready file " + tmp));
    }
    if (std::rename(tmp.c_str(), m.options.ready_file.c_str()) != 0) {
      return fail(
          Status(StatusCode::kUnavailable, "cannot write the ready file " + m.options.ready_file));
    }
  }
  m.ready = true;
  std::vector<std::thread> io_threads;
  for (int i = 1; i < c.io_threads; ++i) io_threads.emplace_back([&m] { m.io.run(); });
  m.io.run();
  for (auto& t : io_threads) t.join();
  m.jobs->shutdown();  // kills a running child; its pair is not registered
  m.workers.join();
  m.room.drop_all();
  const Counters& k = m.counters;
  spdlog::info(
      "stopped: {} frames in ({} over UDP), {} solved, {} poses out; dropped {} stale, {} out of "
      "order, {} bad, "
      "{} unknown-token datagrams, {} subscriber-queue",
      k.frames_in.load(), k.frames_in_udp.load(), k.frames_solved.load(), k.poses_out.load(),
      k.drop_stale.load(), k.drop_out_of_order.load(), k.drop_bad_frame.load(),
      k.drop_unknown_token.load(), k.drop_subscriber_queue.load());
  return 0;
}

}  // namespace hoi::srv
