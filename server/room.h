#pragma once
/// \file
/// The room: its loaded pairs, its performers, its subscribers, and the UDP session tokens.
/// Fan-out: a performer's pose is serialized once and handed to every subscriber that wants
/// it; each subscriber's own bounded queue absorbs its slowness, so nobody waits for anyone.
///
/// Thread safety: every method may be called from any thread. One mutex guards the
/// registries; publish() holds it only to read the subscriber list and store the latest pose.

#include <array>
#include <boost/asio/thread_pool.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/counters.h"
#include "server/live_config.h"
#include "server/message.h"
#include "server/pair_runtime.h"
#include "server/performer.h"
#include "server/vmc_sender.h"

namespace hoi::srv {

using SessionToken = std::array<std::uint8_t, 16>;

class Room {
 public:
  /// `config` is the daemon's live config (performer assignments, limits, the room's name are
  /// read from its current snapshot); it must outlive the room.
  Room(const LiveConfig* config, Counters* counters, boost::asio::thread_pool* workers);

  /// Loads the map of every pair of the current config. A pair whose map fails to load is
  /// logged and left out; the others serve. Returns the number loaded.
  int load_pairs();

  std::string id() const;

  /// A rig's Hello: finds or creates its performer. A detached performer with the same
  /// skeleton and pair resumes (`*resumed`); one driven by a live rig is already_exists.
  Result<std::shared_ptr<Performer>> attach_rig(const std::string& performer,
                                                const body::Skeleton& skeleton,
                                                const std::string& joint_map,
                                                const std::string& pair_id, std::uint64_t session,
                                                bool* resumed);
  void detach_rig(const std::shared_ptr<Performer>& performer, std::uint64_t session);

  /// Adds a subscriber and, atomically with it, queues what a late joiner needs: each wanted
  /// performer's PerformerInfo and latest pose.
  void add_sink(const std::shared_ptr<PoseSink>& sink);
  void remove_sink(const PoseSink* sink);

  /// Worker side: stores `pose` as the performer's latest and fans it out.
  void publish(const Performer& performer, const OutMessagePtr& pose);
  /// Schedules a performer's solve on the worker pool.
  void schedule(std::shared_ptr<Performer> performer);
  /// At shutdown, after the I/O threads have stopped: drops every subscriber and performer,
  /// so no session outlives the io_context its sockets belong to.
  void drop_all();
  /// Runs slow work (creating a performer) on the worker pool, off the I/O strands.
  void run_on_worker(std::function<void()> task);

  /// UDP session tokens: valid while the rig's connection lives.
  SessionToken issue_token(const std::shared_ptr<Performer>& performer);
  void revoke_token(const SessionToken& token);
  std::shared_ptr<Performer> find_token(const std::string& token_bytes) const;

  /// Drops performers detached longer than limits.performer_linger_s (their subscribers get
  /// an inactive PerformerInfo). Called by a periodic timer.
  void sweep(std::int64_t now);

  /// Pairs added, replaced and removed while serving (admin RPC, ReloadConfig). add_pair:
  /// already_exists if the id is taken, unless `replace`; performers on that pair id switch
  /// to the new runtime at their next frame boundary. remove_pair: new rigs can no longer
  /// choose it; performers on it keep it.
  Status add_pair(const std::shared_ptr<const PairRuntime>& pair, bool replace = false);
  Status remove_pair(const std::string& id);
  struct PairView {
    std::shared_ptr<const PairRuntime> pair;
    std::uint32_t performers = 0;
  };
  std::vector<PairView> pairs() const;
  struct PerformerView {
    std::string name, pair_id;
    bool attached = false;
    Performer::Stats stats;
  };
  std::vector<PerformerView> performers() const;

  /// Fatal Errors to every sink at shutdown are sent by the sessions themselves; this lists
  /// the names of the loaded pairs and performers for logs and admin.
  std::vector<std::string> pair_ids() const;
  /// outputs.vmc: where performers send their VMC bundles (worker side).
  VmcSender& vmc() { return vmc_; }
  std::size_t performer_count() const;
  std::size_t subscriber_count() const;

 private:
  void broadcast_locked(const Performer& performer, const OutMessagePtr& message);

  const LiveConfig* config_;
  Counters* counters_;
  boost::asio::thread_pool* workers_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<const PairRuntime>, std::less<>> pairs_;
  struct PerformerEntry {
    std::shared_ptr<Performer> performer;
    OutMessagePtr latest_pose;
  };
  std::map<std::string, PerformerEntry, std::less<>> performers_;
  // Copy-on-write, so publish() copies one pointer under the lock.
  std::shared_ptr<const std::vector<std::shared_ptr<PoseSink>>> sinks_;
  std::map<SessionToken, std::weak_ptr<Performer>> tokens_;
  VmcSender vmc_;
};

}  // namespace hoi::srv
