#include "server/registry.h"

#include <fcntl.h>
#include <google/protobuf/util/json_util.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/common/errno_text.h"
#include "core/common/sha256.h"
#include "core/map/map_file.h"

namespace hoi::srv {

namespace fs = std::filesystem;

namespace {

Status io_error(const std::string& what) {
  return Status(StatusCode::kUnavailable, what + ": " + errno_text(errno));
}

Result<std::string> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found(path + " does not exist or cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Status write_file_atomically(const std::string& path, const std::string& bytes, unsigned mode) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) return io_error("cannot create " + tmp);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      Status s = io_error("cannot write " + tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return s;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    Status s = io_error("cannot sync " + tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return s;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    Status s = io_error("cannot rename " + tmp + " to " + path);
    ::unlink(tmp.c_str());
    return s;
  }
  const std::string dir = fs::path(path).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return Status();
}

std::string Registry::map_path(const std::string& sha256) const {
  return dir_ + "/maps/" + sha256 + ".hoimap";
}

Result<std::vector<hoi::v1::RegistryEntry>> Registry::load() {
  std::lock_guard lock(mu_);
  entries_.clear();
  loaded_ = true;
  const std::string path = dir_ + "/registry.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) return entries_;
  auto text = read_all(path);
  if (!text.ok()) {
    corrupt_ = true;
    return text.status();
  }
  hoi::v1::RegistryFile file;
  const auto st = google::protobuf::util::JsonStringToMessage(*text, &file);
  if (!st.ok() || file.version() != 1) {
    corrupt_ = true;
    return data_loss(
        path + " is corrupt or of an unknown version (" +
        (st.ok() ? "version " + std::to_string(file.version()) : std::string(st.message())) +
        "); registered pairs are not restored and registry writes are refused until it is fixed");
  }
  for (const auto& e : file.entries()) entries_.push_back(e);
  return entries_;
}

Result<std::string> Registry::store_map(const std::string& map_path_in) {
  HOI_ASSIGN_OR_RETURN(const std::string bytes, read_all(map_path_in));
  // Full validation before anything is stored.
  auto data = map::decode_map(bytes);
  if (!data.ok()) return invalid_argument(map_path_in + ": " + data.status().message());
  const std::string sha = to_hex(sha256(bytes));
  std::error_code ec;
  fs::create_directories(dir_ + "/maps", ec);
  if (ec)
    return Status(StatusCode::kUnavailable, "cannot create " + dir_ + "/maps: " + ec.message());
  const std::string dest = map_path(sha);
  if (!fs::exists(dest, ec)) HOI_RETURN_IF_ERROR(write_file_atomically(dest, bytes));
  return sha;
}

Status Registry::write_locked(const std::vector<hoi::v1::RegistryEntry>& entries) {
  if (corrupt_)
    return failed_precondition(dir_ + "/registry.json is corrupt; fix or remove it first");
  hoi::v1::RegistryFile file;
  file.set_version(1);
  for (const auto& e : entries) *file.add_entries() = e;
  std::string json;
  google::protobuf::util::JsonPrintOptions opt;
  opt.add_whitespace = true;
  opt.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(file, &json, opt).ok())
    return internal_error("registry encoding failed");
  std::error_code ec;
  fs::create_directories(dir_, ec);
  return write_file_atomically(dir_ + "/registry.json", json);
}

Status Registry::add(const hoi::v1::RegistryEntry& entry, bool replace) {
  std::lock_guard lock(mu_);
  std::vector<hoi::v1::RegistryEntry> next = entries_;
  bool replaced = false;
  for (auto& e : next) {
    if (e.pair().pair_id() == entry.pair().pair_id()) {
      if (!replace) {
        return Status(StatusCode::kAlreadyExists,
                      "pair '" + entry.pair().pair_id() + "' is already registered");
      }
      e = entry;
      replaced = true;
    }
  }
  if (!replaced) next.push_back(entry);
  HOI_RETURN_IF_ERROR(write_locked(next));
  entries_ = std::move(next);
  return Status();
}

Status Registry::remove(const std::string& pair_id) {
  std::lock_guard lock(mu_);
  std::vector<hoi::v1::RegistryEntry> next;
  bool found = false;
  for (const auto& e : entries_) {
    if (e.pair().pair_id() == pair_id) {
      found = true;
    } else {
      next.push_back(e);
    }
  }
  if (!found) return not_found("pair '" + pair_id + "' is not registered");
  HOI_RETURN_IF_ERROR(write_locked(next));
  entries_ = std::move(next);
  return Status();
}

}  // namespace hoi::srv

namespace hoi::srv {

int Registry::collect_garbage() {
  std::lock_guard lock(mu_);
  if (corrupt_ || !loaded_) return 0;  // without a trustworthy registry, keep everything
  std::set<std::string> keep;
  for (const auto& e : entries_) keep.insert(e.map_sha256() + ".hoimap");
  int removed = 0;
  std::error_code ec;
  for (const auto& f : fs::directory_iterator(dir_ + "/maps", ec)) {
    const std::string name = f.path().filename().string();
    if (keep.count(name) != 0) continue;
    if (name.size() > 4 && (name.ends_with(".hoimap") || name.ends_with(".tmp"))) {
      std::error_code rm;
      if (fs::remove(f.path(), rm)) ++removed;
    }
  }
  std::error_code rm;
  if (fs::remove(dir_ + "/registry.json.tmp", rm)) ++removed;
  return removed;
}

}  // namespace hoi::srv
