#include "server/room.h"

#include <openssl/rand.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/post.hpp>

#include "protocol/codec.h"

namespace hoi::srv {

Room::Room(const LiveConfig* config, Counters* counters, boost::asio::thread_pool* workers)
    : config_(config),
      counters_(counters),
      workers_(workers),
      sinks_(std::make_shared<const std::vector<std::shared_ptr<PoseSink>>>()),
      vmc_(config, counters) {}

std::string Room::id() const { return config_->get()->room; }

int Room::load_pairs() {
  int loaded = 0;
  const auto config = config_->get();
  for (const PairConfig& pc : config->pairs) {
    auto rt = PairRuntime::load(pc, *config);
    if (!rt.ok()) {
      spdlog::error("pair '{}' not loaded: {}", pc.id, rt.status().message());
      continue;
    }
    const auto& stats = (*rt)->map->data();
    spdlog::info("pair '{}' loaded from {} ({} tets, target object '{}')", pc.id, pc.map,
                 stats.tets.size(), pc.target_object);
    std::lock_guard lock(mu_);
    pairs_[pc.id] = *rt;
    ++loaded;
  }
  return loaded;
}

Result<std::shared_ptr<Performer>> Room::attach_rig(const std::string& name,
                                                    const body::Skeleton& skeleton,
                                                    const std::string& joint_map,
                                                    const std::string& pair_id,
                                                    std::uint64_t session, bool* resumed) {
  *resumed = false;
  const std::string map_name = joint_map.empty() ? "auto" : joint_map;
  std::shared_ptr<const PairRuntime> pair;
  const auto config = config_->get();
  {
    std::lock_guard lock(mu_);
    // Which pair: the Hello's, else the config's assignment, else the only pair.
    std::string want = pair_id;
    if (want.empty()) {
      for (const PerformerConfig& p : config->performers) {
        if (p.name == name) want = p.pair;
      }
    }
    if (want.empty()) {
      if (pairs_.size() != 1) {
        return not_found(
            "the room has " + std::to_string(pairs_.size()) +
            " pairs; name one in Hello.pair_id (or assign the performer in the config)");
      }
      want = pairs_.begin()->first;
    }
    auto pit = pairs_.find(want);
    if (pit == pairs_.end())
      return not_found("pair '" + want + "' is not loaded in room '" + config->room + "'");
    pair = pit->second;
    if (auto it = performers_.find(name); it != performers_.end()) {
      std::shared_ptr<Performer> p = it->second.performer;
      if (p->pair_id() == pair->config.id && wire::same_skeleton(p->skeleton(), skeleton) &&
          p->joint_map() == map_name) {
        HOI_RETURN_IF_ERROR(p->attach(session));
        *resumed = true;
        it->second.latest_pose = nullptr;  // late joiners must not get the old stream's pose
        // Subscribers learn that the stream restarts (its sequence numbers start afresh).
        broadcast_locked(*p, p->info(true));
        return p;
      }
      if (p->detached_since() < 0) {
        return Status(StatusCode::kAlreadyExists,
                      "performer '" + name + "' is driven by another live rig");
      }
    } else if (static_cast<int>(performers_.size()) >= config->limits.max_performers) {
      return Status(StatusCode::kResourceExhausted,
                    "the room has its maximum of " + std::to_string(config->limits.max_performers) +
                        " performers");
    }
  }
  // Build the performer (and its retargeter) without holding the lock: publish() needs it.
  const int queue = pair->config.latest_frame_wins ? 1 : config->limits.frame_queue;
  HOI_ASSIGN_OR_RETURN(auto p,
                       Performer::create(name, skeleton, map_name, pair, queue, this, counters_));
  p->set_rate_limit(config->limits.max_frame_rate_hz);
  HOI_RETURN_IF_ERROR(p->attach(session));
  std::lock_guard lock(mu_);
  if (auto it = performers_.find(name); it != performers_.end()) {
    if (it->second.performer->detached_since() < 0) {
      return Status(StatusCode::kAlreadyExists,
                    "performer '" + name + "' is driven by another live rig");
    }
    // A different skeleton or pair: the old performer leaves, the new one starts.
    broadcast_locked(*it->second.performer, it->second.performer->info(false));
    performers_.erase(it);
  }
  if (static_cast<int>(performers_.size()) >= config->limits.max_performers) {
    return Status(StatusCode::kResourceExhausted,
                  "the room has its maximum of " + std::to_string(config->limits.max_performers) +
                      " performers");
  }
  performers_[name] = PerformerEntry{p, nullptr};
  broadcast_locked(*p, p->info(true));
  return p;
}

void Room::detach_rig(const std::shared_ptr<Performer>& performer, std::uint64_t session) {
  performer->detach(session, now_us());
}

void Room::add_sink(const std::shared_ptr<PoseSink>& sink) {
  std::lock_guard lock(mu_);
  auto next = std::make_shared<std::vector<std::shared_ptr<PoseSink>>>(*sinks_);
  next->push_back(sink);
  sinks_ = std::move(next);
  for (const auto& [name, entry] : performers_) {
    if (!sink->wants(name)) continue;
    sink->deliver(entry.performer->info(true));
    if (entry.latest_pose) sink->deliver(entry.latest_pose);
  }
}

void Room::remove_sink(const PoseSink* sink) {
  std::lock_guard lock(mu_);
  auto next = std::make_shared<std::vector<std::shared_ptr<PoseSink>>>();
  next->reserve(sinks_->size());
  for (const auto& s : *sinks_) {
    if (s.get() != sink) next->push_back(s);
  }
  sinks_ = std::move(next);
}

void Room::broadcast_locked(const Performer& performer, const OutMessagePtr& message) {
  for (const auto& s : *sinks_) {
    if (s->wants(performer.name())) s->deliver(message);
  }
}

void Room::publish(const Performer& performer, const OutMessagePtr& pose) {
  // Under the lock, so a subscriber added concurrently sees either this pose in its
  // snapshot or live, never neither and never before the PerformerInfo.
  std::lock_guard lock(mu_);
  auto it = performers_.find(performer.name());
  if (it == performers_.end() || it->second.performer.get() != &performer) return;  // it left
  it->second.latest_pose = pose;
  std::uint64_t delivered = 0;
  for (const auto& s : *sinks_) {
    if (s->wants(performer.name())) {
      s->deliver(pose);
      ++delivered;
    }
  }
  counters_->poses_out.fetch_add(delivered, std::memory_order_relaxed);
}

void Room::schedule(std::shared_ptr<Performer> performer) {
  boost::asio::post(*workers_, [p = std::move(performer)] { p->run(); });
}

void Room::drop_all() {
  std::lock_guard lock(mu_);
  sinks_ = std::make_shared<const std::vector<std::shared_ptr<PoseSink>>>();
  performers_.clear();
  tokens_.clear();
}

void Room::run_on_worker(std::function<void()> task) {
  boost::asio::post(*workers_, std::move(task));
}

SessionToken Room::issue_token(const std::shared_ptr<Performer>& performer) {
  SessionToken t{};
  if (RAND_bytes(t.data(), static_cast<int>(t.size())) != 1) {
    // OpenSSL's generator failing is not a client's fault; fall back to a weaker source.
    for (auto& b : t) b = static_cast<std::uint8_t>(now_us() * 2654435761u >> 13);
  }
  std::lock_guard lock(mu_);
  tokens_[t] = performer;
  return t;
}

void Room::revoke_token(const SessionToken& token) {
  std::lock_guard lock(mu_);
  tokens_.erase(token);
}

std::shared_ptr<Performer> Room::find_token(const std::string& bytes) const {
  if (bytes.size() != 16) return nullptr;
  SessionToken t{};
  std::copy(bytes.begin(), bytes.end(), t.begin());
  std::lock_guard lock(mu_);
  auto it = tokens_.find(t);
  return it == tokens_.end() ? nullptr : it->second.lock();
}

void Room::sweep(std::int64_t now) {
  std::lock_guard lock(mu_);
  const double linger_s = config_->get()->limits.performer_linger_s;
  const auto linger_us = static_cast<std::int64_t>(linger_s * 1e6);
  for (auto it = performers_.begin(); it != performers_.end();) {
    const std::int64_t since = it->second.performer->detached_since();
    if (since >= 0 && now - since >= linger_us) {
      spdlog::info("performer '{}' left (no rig for {:.0f} s)", it->first, linger_s);
      broadcast_locked(*it->second.performer, it->second.performer->info(false));
      it = performers_.erase(it);
    } else {
      ++it;
    }
  }
}

Status Room::add_pair(const std::shared_ptr<const PairRuntime>& pair, bool replace) {
  std::vector<std::shared_ptr<Performer>> on_pair;
  {
    std::lock_guard lock(mu_);
    if (!replace && pairs_.count(pair->config.id) != 0) {
      return Status(StatusCode::kAlreadyExists,
                    "pair '" + pair->config.id + "' already exists in room '" + id() + "'");
    }
    pairs_[pair->config.id] = pair;
    // Performers on this pair id (live or lingering, e.g. after a remove and re-add) switch.
    for (const auto& [name, e] : performers_) {
      if (e.performer->pair_id() == pair->config.id && e.performer->pair() != pair)
        on_pair.push_back(e.performer);
    }
  }
  for (const auto& p : on_pair) {
    if (Status s = p->switch_pair(pair); !s.ok()) {
      spdlog::error("performer '{}' keeps its old map of pair '{}': {}", p->name(), pair->config.id,
                    s.message());
    }
  }
  return Status();
}

Status Room::remove_pair(const std::string& id) {
  std::lock_guard lock(mu_);
  if (pairs_.erase(id) == 0) return not_found("pair '" + id + "' is not loaded");
  return Status();
}

std::vector<Room::PairView> Room::pairs() const {
  std::lock_guard lock(mu_);
  std::vector<PairView> out;
  for (const auto& [id, p] : pairs_) {
    PairView v{p, 0};
    for (const auto& [name, e] : performers_) {
      if (e.performer->pair_id() == id) ++v.performers;
    }
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<Room::PerformerView> Room::performers() const {
  std::lock_guard lock(mu_);
  std::vector<PerformerView> out;
  for (const auto& [name, e] : performers_) {
    out.push_back(PerformerView{name, e.performer->pair_id(), e.performer->detached_since() < 0,
                                e.performer->stats()});
  }
  return out;
}

std::vector<std::string> Room::pair_ids() const {
  std::lock_guard lock(mu_);
  std::vector<std::string> out;
  for (const auto& [id, p] : pairs_) out.push_back(id);
  return out;
}
std::size_t Room::performer_count() const {
  std::lock_guard lock(mu_);
  return performers_.size();
}
std::size_t Room::subscriber_count() const {
  std::lock_guard lock(mu_);
  return sinks_->size();
}

}  // namespace hoi::srv
