#include "server/message.h"

#include <mutex>
#include <vector>

#include "protocol/framing.h"

namespace hoi::srv {
namespace {

// Messages kept for reuse: enough for every subscriber queue of a busy room; a message whose
// buffer grew past kMaxKeptBytes (a large PerformerInfo) is freed instead of kept.
constexpr std::size_t kMaxFree = 4096;
constexpr std::size_t kMaxKeptBytes = 64 * 1024;

class Pool {
 public:
  OutMessage* take() {
    {
      std::lock_guard lock(mu_);
      if (!free_.empty()) {
        OutMessage* m = free_.back();
        free_.pop_back();
        return m;
      }
      ++allocated_;
    }
    return new OutMessage();
  }

  void give_back(OutMessage* m) {
    if (m->bytes.capacity() <= kMaxKeptBytes) {
      m->bytes.clear();
      std::lock_guard lock(mu_);
      if (free_.size() < kMaxFree) {
        if (free_.capacity() == 0) free_.reserve(kMaxFree);
        free_.push_back(m);
        return;
      }
    }
    delete m;
  }

  MessagePoolStats stats() {
    std::lock_guard lock(mu_);
    return {allocated_};
  }

 private:
  std::mutex mu_;
  std::vector<OutMessage*> free_;
  std::size_t allocated_ = 0;
};

// Never destroyed: messages may be released by threads still running at exit.
Pool& pool() {
  static Pool* p = new Pool();
  return *p;
}

}  // namespace

void intrusive_ptr_add_ref(const OutMessage* m) noexcept {
  m->refs_.fetch_add(1, std::memory_order_relaxed);
}

void intrusive_ptr_release(const OutMessage* m) noexcept {
  if (m->refs_.fetch_sub(1, std::memory_order_acq_rel) == 1)
    pool().give_back(const_cast<OutMessage*>(m));
}

OutMessagePtr make_message(const hoi::v1::Envelope& envelope, bool droppable, bool is_pose) {
  OutMessage* m = pool().take();
  wire::append_delimited(envelope, &m->bytes);
  // Headroom for next time: a pose grows by a byte or two as its varints (sequence, times)
  // grow, and a recycled buffer sized to the last one exactly would reallocate. Only a new or
  // outgrown buffer is enlarged (once), so the envelope is sized once per message.
  const std::size_t size = m->bytes.size();
  if (m->bytes.capacity() < size + size / 8 + 16) m->bytes.reserve(size + size / 4 + 16);
  std::size_t p = 0;
  while (p < m->bytes.size() && (static_cast<unsigned char>(m->bytes[p]) & 0x80) != 0) ++p;
  m->prefix = p + 1;
  m->droppable = droppable;
  m->is_pose = is_pose;
  return OutMessagePtr(m);
}

MessagePoolStats message_pool_stats() { return pool().stats(); }

}  // namespace hoi::srv
