#pragma once
/// \file
/// Background preprocessing jobs of the admin RPC: `RegisterPair` from a pair spec runs
/// `hoi-preprocess pair --progress=json` as a child process, so TetGen (AGPL) stays out of
/// the daemon and a crash or hang of the tool cannot hurt it. The child is niced, in its own
/// process group, dies with the daemon (PR_SET_PDEATHSIG), and is killed at the time limit.
/// Its stdout (one JSON progress event per line) feeds GetJob; its stderr's last lines are
/// the job's log tail. One job runs at a time (the tool uses every core); the others queue.
///
/// Jobs live in memory: a daemon restart forgets them, and a pair whose job had not finished
/// is simply not registered (the registry is written only when a finished map is installed).
///
/// Thread safety: every method may be called from any thread; one runner thread runs jobs.

#include <sys/types.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "core/common/status.h"
#include "hoi/v1/admin.pb.h"
#include "server/config.h"

namespace hoi::srv {

class JobRunner {
 public:
  /// Called on the runner thread with a finished, fold-checked map file; installs it (stores,
  /// registers, swaps in) and returns the pair as served.
  using InstallFn = std::function<Result<hoi::v1::Pair>(const hoi::v1::RegisterPairRequest&,
                                                        const std::string& map)>;

  /// `work_dir` holds one directory per job (removed when it ends; emptied at start).
  JobRunner(JobsConfig config, std::string preprocess, std::string work_dir, InstallFn install);
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  /// Queues a job for `req` (already validated by the caller). resource_exhausted when
  /// max_queued jobs wait; already_exists when a job for the same pair is queued or running.
  Result<std::string> submit(const hoi::v1::RegisterPairRequest& req);
  Result<hoi::v1::Job> get(const std::string& id) const;
  Result<hoi::v1::Job> cancel(const std::string& id);
  std::vector<hoi::v1::Job> list() const;
  /// Jobs by state (for /metrics).
  std::map<hoi::v1::Job::State, int> counts() const;
  /// Kills a running child, cancels the queue, joins the runner. Idempotent.
  void shutdown();

 private:
  struct Entry {
    hoi::v1::Job job;
    hoi::v1::RegisterPairRequest req;
    bool cancel_requested = false;
  };
  void run_loop();
  void run_one(const std::string& id);
  /// Runs the child to completion, updating the job as it reports; fills exit code/error.
  void supervise(const std::string& id, const hoi::v1::RegisterPairRequest& req,
                 const std::string& dir);
  Entry* find_locked(const std::string& id);
  const Entry* find_locked(const std::string& id) const;

  JobsConfig config_;
  std::string preprocess_, work_dir_;
  InstallFn install_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Entry> jobs_;  // the last kKeep jobs, oldest first
  std::deque<std::string> queue_;
  pid_t child_ = -1;  // the running job's process group, -1 when none
  std::uint64_t next_id_ = 1;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace hoi::srv
