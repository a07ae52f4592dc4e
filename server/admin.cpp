#include "server/admin.h"

#include <openssl/rand.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <filesystem>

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

AdminService::AdminService(ServerContext* ctx, Registry* registry, std::string admin_token,
                           std::string config_path)
    : ctx_(ctx),
      store_(ctx, registry),
      reloader_(ctx, &store_, std::move(config_path)),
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
}

}  // namespace hoi::srv
