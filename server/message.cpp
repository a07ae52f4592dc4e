#include "server/message.h"

#include "server/protocol/framing.h"

namespace hoi::srv {

OutMessagePtr make_message(const hoi::v1::Envelope& envelope, bool droppable, bool is_pose) {
  auto m = std::make_shared<OutMessage>();
  m->bytes.reserve(envelope.ByteSizeLong() + 5);
  proto::append_delimited(envelope, &m->bytes);
  std::size_t p = 0;
  while (p < m->bytes.size() && (static_cast<unsigned char>(m->bytes[p]) & 0x80) != 0) ++p;
  m->prefix = p + 1;
  m->droppable = droppable;
  m->is_pose = is_pose;
  return m;
}

}  // namespace hoi::srv
