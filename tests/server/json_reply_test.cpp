// The daemon's JSON: protobuf's mapping with the proto field names and every field, and the
// UTF-8 scrub that lets a client's bytes into an error message.
#include "server/json_reply.h"

#include <gtest/gtest.h>

#include "hoi/v1/admin.pb.h"
#include "hoi/v1/web.pb.h"

namespace hoi::srv {
namespace {

TEST(JsonReply, ProtoFieldNamesEveryFieldAndEscapes) {
  hoi::v1::RoomPair p;
  p.set_id("a \"quoted\" pair\n");
  auto j = to_json(p);
  ASSERT_TRUE(j.ok()) << j.status().to_string();
  EXPECT_EQ(
      *j,
      R"({"id":"a \"quoted\" pair\n","target_object":"","source_object":"","preset":"","loaded":false})");
  hoi::v1::RoomObject o;
  o.set_id("x");
  o.mutable_room_from_object()->add_position(1.5);
  // An absent optional mesh is no key at all (the viewer reads it as "no mesh"); a plain field
  // is printed even when empty.
  EXPECT_EQ(
      *to_json(o),
      R"({"id":"x","room_from_object":{"position":[1.5],"yaw_deg":0},"placement_origin":""})");
}

TEST(JsonReply, InvalidUtf8IsReplacedNotPrinted) {
  EXPECT_EQ(utf8_or_replaced("plain ascii"), "plain ascii");
  EXPECT_EQ(utf8_or_replaced("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"),
            "caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80");
  const std::string bad[] = {"\xFF",    "\xC3", "\xC0\x80", "\xED\xA0\x80", "\xF4\x90\x80\x80",
                             "\xE2\x82"};
  for (const std::string& b : bad) {
    const std::string fixed = utf8_or_replaced("a" + b + "z");
    EXPECT_EQ(fixed.front(), 'a');
    EXPECT_EQ(fixed.back(), 'z');
    EXPECT_NE(fixed.find("\xEF\xBF\xBD"), std::string::npos) << fixed;
    hoi::v1::TwirpError e;
    e.set_msg(fixed);
    EXPECT_TRUE(to_json(e).ok()) << fixed;
  }
}

}  // namespace
}  // namespace hoi::srv
