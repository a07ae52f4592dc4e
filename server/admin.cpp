#include "server/admin.h"

#include <openssl/rand.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <boost/asio/ip/address.hpp>
#include <filesystem>

#include "protocol/codec.h"
#include "server/tokens.h"

namespace hoi::srv {

namespace fs = std::filesystem;
namespace v1 = hoi::v1;

Result<std::string> load_admin_token(const std::string& file, const std::string& store,
                                     std::string* created_path) {
  const std::string path = file.empty() ? store + "/admin.token" : file;
  std::error_code ec;
  if (fs::exists(path, ec)) return read_token_file(path);
  if (!file.empty()) return not_found("admin token file " + file + " does not exist");
  unsigned char raw[32];
  if (RAND_bytes(raw, sizeof raw) != 1) return internal_error("no randomness for the admin token");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (unsigned char b : raw) {
    token += kHex[b >> 4];
    token += kHex[b & 15];
  }
  fs::create_directories(store, ec);
  HOI_RETURN_IF_ERROR(write_file_atomically(path, token + "\n", 0600));
  ::chmod(path.c_str(), 0600);
  *created_path = path;
  return token;
}

AdminService::AdminService(ServerContext* ctx, Registry* registry, PlacementStore* placements,
                           std::string admin_token, std::string config_path)
    : ctx_(ctx),
      store_(ctx, registry),
      reloader_(ctx, &store_, placements, std::move(config_path)),
      twirp_("hoi.v1.Admin", std::move(admin_token), ctx->counters, &ctx->warn) {
  add_methods();
}

void AdminService::add_methods() {
  twirp_.method<v1::ListPairsRequest, v1::ListPairsResponse>(
      "ListPairs", [this](const v1::ListPairsRequest&) -> Result<v1::ListPairsResponse> {
        return store_.list();
      });
  twirp_.method<v1::GetPairRequest, v1::Pair>(
      "GetPair", [this](const v1::GetPairRequest& req) { return store_.get(req.pair_id()); });
  twirp_.method<v1::RegisterPairRequest, v1::RegisterPairResponse>(
      "RegisterPair",
      [this](const v1::RegisterPairRequest& req) -> Result<v1::RegisterPairResponse> {
        HOI_RETURN_IF_ERROR(store_.validate(req));
        v1::RegisterPairResponse res;
        if (!req.map_path().empty()) {
          HOI_ASSIGN_OR_RETURN(*res.mutable_pair(), store_.install(req, req.map_path()));
          return res;
        }
        if (jobs_ == nullptr)
          return Status(StatusCode::kUnavailable, "background jobs are not available");
        HOI_ASSIGN_OR_RETURN(const std::string id, jobs_->submit(req));
        spdlog::info("admin: {} queued to build pair '{}'", id, req.pair_id());
        res.set_job_id(id);
        return res;
      });
  twirp_.method<v1::GetJobRequest, v1::Job>(
      "GetJob", [this](const v1::GetJobRequest& req) -> Result<v1::Job> {
        if (jobs_ == nullptr) return not_found("no job '" + req.job_id() + "'");
        return jobs_->get(req.job_id());
      });
  twirp_.method<v1::CancelJobRequest, v1::Job>(
      "CancelJob", [this](const v1::CancelJobRequest& req) -> Result<v1::Job> {
        if (jobs_ == nullptr) return not_found("no job '" + req.job_id() + "'");
        return jobs_->cancel(req.job_id());
      });
  twirp_.method<v1::ListJobsRequest, v1::ListJobsResponse>(
      "ListJobs", [this](const v1::ListJobsRequest&) -> Result<v1::ListJobsResponse> {
        v1::ListJobsResponse res;
        if (jobs_ != nullptr) {
          for (auto& j : jobs_->list()) *res.add_jobs() = std::move(j);
        }
        return res;
      });
  twirp_.method<v1::RemovePairRequest, v1::RemovePairResponse>(
      "RemovePair", [this](const v1::RemovePairRequest& req) -> Result<v1::RemovePairResponse> {
        HOI_RETURN_IF_ERROR(store_.remove(req.pair_id()));
        return v1::RemovePairResponse();
      });
  twirp_.method<v1::ListSessionsRequest, v1::ListSessionsResponse>(
      "ListSessions", [this](const v1::ListSessionsRequest&) -> Result<v1::ListSessionsResponse> {
        const Room& room = *ctx_->room;
        v1::ListSessionsResponse res;
        for (const auto& p : room.performers()) {
          auto* o = res.add_performers();
          o->set_performer(p.name);
          o->set_pair_id(p.pair_id);
          o->set_attached(p.attached);
          o->set_frames(p.stats.frames);
          o->set_solved(p.stats.solved);
          o->set_dropped(p.stats.dropped);
          o->set_last_solve_us(p.stats.last_solve_us);
        }
        res.set_subscribers(static_cast<std::uint32_t>(room.subscriber_count()));
        res.set_connections(static_cast<std::uint32_t>(ctx_->session_count()));
        return res;
      });
  twirp_.method<v1::ReloadConfigRequest, v1::ReloadConfigResponse>(
      "ReloadConfig", [this](const v1::ReloadConfigRequest&) { return reloader_.reload(); });
  add_vmc_methods();
  add_placement_methods();
}

void AdminService::add_placement_methods() {
  twirp_.method<v1::SetObjectPlacementRequest, v1::ObjectPlacementResponse>(
      "SetObjectPlacement",
      [this](const v1::SetObjectPlacementRequest& req) -> Result<v1::ObjectPlacementResponse> {
        if (!req.has_placement()) return invalid_argument("placement: missing");
        HOI_RETURN_IF_ERROR(validate_placement(req.placement()));
        return reloader_.set_placement(req.placement());
      });
  twirp_.method<v1::ClearObjectPlacementRequest, v1::ObjectPlacementResponse>(
      "ClearObjectPlacement",
      [this](const v1::ClearObjectPlacementRequest& req) -> Result<v1::ObjectPlacementResponse> {
        if (!wire::valid_name(req.object_id())) {
          return invalid_argument("object_id: must be 1-64 characters of [A-Za-z0-9_.-], got '" +
                                  req.object_id() + "'");
        }
        return reloader_.clear_placement(req.object_id());
      });
}

namespace {

// Receivers the RPC may grow the list to: each pose is sent to each of its performer's.
constexpr std::size_t kMaxVmcReceivers = 64;

v1::VmcReceiver to_proto(const VmcReceiverConfig& r) {
  v1::VmcReceiver out;
  out.set_host(r.host);
  out.set_port(r.port);
  out.set_performer(r.performer);
  return out;
}

// host:port as a receiver's key: the host as given (an IP literal) or canonical when it parses.
Result<std::string> canonical_ip(const std::string& host) {
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address(host == "localhost" ? "127.0.0.1" : host, ec);
  if (ec)
    return invalid_argument("host: must be an IP address (e.g. 192.168.1.30), got '" + host + "'");
  return a.to_string();
}

Result<std::uint16_t> receiver_port(std::uint32_t port) {
  if (port == 0) return std::uint16_t{39539};
  if (port > 65535) return invalid_argument("port: must be 1-65535, got " + std::to_string(port));
  return static_cast<std::uint16_t>(port);
}

}  // namespace

// The receivers live in the config snapshot (the one owner, LiveConfig): a change publishes a
// new snapshot, under the pair store's lock that ReloadConfig also holds, so the two never
// publish over each other.
void AdminService::add_vmc_methods() {
  twirp_.method<v1::ListVmcReceiversRequest, v1::ListVmcReceiversResponse>(
      "ListVmcReceivers",
      [this](const v1::ListVmcReceiversRequest&) -> Result<v1::ListVmcReceiversResponse> {
        v1::ListVmcReceiversResponse res;
        for (const VmcReceiverConfig& r : ctx_->config->get()->vmc_receivers)
          *res.add_receivers() = to_proto(r);
        return res;
      });
  twirp_.method<v1::AddVmcReceiverRequest, v1::VmcReceiver>(
      "AddVmcReceiver", [this](const v1::AddVmcReceiverRequest& req) -> Result<v1::VmcReceiver> {
        VmcReceiverConfig rc;
        HOI_ASSIGN_OR_RETURN(rc.host, canonical_ip(req.receiver().host()));
        HOI_ASSIGN_OR_RETURN(rc.port, receiver_port(req.receiver().port()));
        rc.performer = req.receiver().performer();
        if (!wire::valid_name(rc.performer)) {
          return invalid_argument("performer: must be 1-64 characters of [A-Za-z0-9_.-], got '" +
                                  rc.performer + "'");
        }
        const auto lock = store_.lock();
        RoomConfig next = *ctx_->config->get();
        for (const VmcReceiverConfig& r : next.vmc_receivers) {
          if (r.host == rc.host && r.port == rc.port) {
            return Status(StatusCode::kAlreadyExists,
                          "receiver " + rc.host + ":" + std::to_string(rc.port) +
                              " exists (performer '" + r.performer + "')");
          }
        }
        if (next.vmc_receivers.size() >= kMaxVmcReceivers) {
          return Status(
              StatusCode::kResourceExhausted,
              "the room has its maximum of " + std::to_string(kMaxVmcReceivers) + " VMC receivers");
        }
        next.vmc_receivers.push_back(rc);
        ctx_->config->publish(std::move(next));
        spdlog::info("admin: VMC receiver {}:{} added for performer '{}'", rc.host, rc.port,
                     rc.performer);
        return to_proto(rc);
      });
  twirp_.method<v1::RemoveVmcReceiverRequest, v1::RemoveVmcReceiverResponse>(
      "RemoveVmcReceiver",
      [this](const v1::RemoveVmcReceiverRequest& req) -> Result<v1::RemoveVmcReceiverResponse> {
        HOI_ASSIGN_OR_RETURN(const std::string host, canonical_ip(req.host()));
        HOI_ASSIGN_OR_RETURN(const std::uint16_t port, receiver_port(req.port()));
        const auto lock = store_.lock();
        RoomConfig next = *ctx_->config->get();
        const auto before = next.vmc_receivers.size();
        std::erase_if(next.vmc_receivers,
                      [&](const VmcReceiverConfig& r) { return r.host == host && r.port == port; });
        if (next.vmc_receivers.size() == before)
          return not_found("no VMC receiver " + host + ":" + std::to_string(port));
        ctx_->config->publish(std::move(next));
        spdlog::info("admin: VMC receiver {}:{} removed", host, port);
        return v1::RemoveVmcReceiverResponse();
      });
}

}  // namespace hoi::srv
