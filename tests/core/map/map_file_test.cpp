#include "core/map/map_file.h"

#include <gmock/gmock.h>
#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/common/sha256.h"
#include "core/map/spatial_map.h"
#include "hoi/v1/map.pb.h"
#include "tests/core/known_bug.h"
#include "tests/core/map/test_maps.h"

namespace hoi::map {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr char kMagicBytes[] = "HOIMAP\r\n";

std::uint64_t read_le(std::string_view s, std::size_t offset, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    v |= static_cast<std::uint64_t>(
             static_cast<unsigned char>(s[offset + static_cast<std::size_t>(i)]))
         << (8 * i);
  }
  return v;
}

void write_le(std::string* s, std::size_t offset, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    (*s)[offset + static_cast<std::size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
  }
}

// A .hoimap built by hand from the layout in proto/hoi/v1/map.proto, independently of
// encode_map: magic, version, reserved zero, payload length, SHA-256 of the payload.
std::string frame(std::string_view payload, std::uint32_t version = kMapFormatVersion) {
  std::string out(kMagicBytes, 8);
  out.resize(kMapHeaderBytes, '\0');
  write_le(&out, 8, version, 4);
  write_le(&out, 16, payload.size(), 8);
  const Sha256Digest digest = sha256(payload);
  std::memcpy(out.data() + 24, digest.data(), digest.size());
  out.append(payload);
  return out;
}

// Re-frames `file` after its payload was edited, so the checksum no longer protects it.
std::string reframe(const std::string& file) {
  return frame(std::string_view(file).substr(kMapHeaderBytes),
               static_cast<std::uint32_t>(read_le(file, 8, 4)));
}

hoi::v1::SpatialMapFile parse_payload(const std::string& file) {
  hoi::v1::SpatialMapFile f;
  EXPECT_TRUE(f.ParseFromString(file.substr(kMapHeaderBytes)));
  return f;
}

std::string frame_message(const hoi::v1::SpatialMapFile& f) {
  std::string payload;
  EXPECT_TRUE(f.SerializeToString(&payload));
  return frame(payload);
}

void expect_data_loss(const Result<MapData>& r, const std::string& fragment) {
  ASSERT_FALSE(r.ok()) << "accepted; expected an error mentioning '" << fragment << "'";
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss) << r.status().to_string();
  EXPECT_THAT(r.status().message(), HasSubstr(fragment));
}

class MapFileOnDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("hoi_map_file_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// --- Layout and round trips ----------------------------------------------------------------

TEST(MapFile, HeaderLayout) {
  const MapData d = test::make_test_map();
  const std::string bytes = encode_map(d);
  ASSERT_GT(bytes.size(), kMapHeaderBytes);
  EXPECT_EQ(bytes.substr(0, 8), std::string(kMagicBytes, 8));
  EXPECT_EQ(read_le(bytes, 8, 4), kMapFormatVersion);
  EXPECT_EQ(read_le(bytes, 12, 4), 0u);
  EXPECT_EQ(read_le(bytes, 16, 8), bytes.size() - kMapHeaderBytes);
  const Sha256Digest digest = sha256(std::string_view(bytes).substr(kMapHeaderBytes));
  EXPECT_EQ(std::memcmp(bytes.data() + 24, digest.data(), 32), 0);
  EXPECT_EQ(frame(std::string_view(bytes).substr(kMapHeaderBytes)), bytes);
  EXPECT_EQ(frame_map_payload(std::string_view(bytes).substr(kMapHeaderBytes)), bytes);
  EXPECT_EQ(frame_map_payload(""), frame(""));
  // The payload carries the version too, and the data in the documented units and layout.
  const hoi::v1::SpatialMapFile f = parse_payload(bytes);
  EXPECT_EQ(f.format_version(), kMapFormatVersion);
  EXPECT_EQ(f.source_positions_size(), 3 * 64);
  EXPECT_EQ(f.tets_size(), 4 * 162);
  EXPECT_EQ(f.tet_regions().size(), 162u);
  EXPECT_EQ(f.tet_regions()[13 * 6], 2);  // INTERIOR
  EXPECT_EQ(f.tet_regions()[0], 1);       // EXTERIOR
  EXPECT_EQ(f.parameters().outer_radius_m(), 10.0);
}

TEST(MapFile, EncodeDecodeRoundTrip) {
  for (bool floor_mode : {false, true}) {
    const MapData d =
        test::make_test_map(test::general_affine(), test::general_shift(), floor_mode);
    const std::string bytes = encode_map(d);
    EXPECT_EQ(encode_map(d), bytes);  // deterministic
    const Result<MapData> back = decode_map(bytes);
    ASSERT_TRUE(back.ok()) << back.status().to_string();
    test::expect_map_data_eq(*back, d);
    EXPECT_EQ(encode_map(*back), bytes);
  }
}

TEST(MapFile, RoundTripKeepsExtremeValuesBitForBit) {
  MapData d = test::make_test_map();
  d.target_positions[10] = Vec3(std::numeric_limits<double>::denorm_min(), -0.0, 1e300);
  d.target_positions[11] = Vec3(std::nextafter(1.0, 2.0), -std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::epsilon());
  d.stats.min_jacobian_det = -std::numeric_limits<double>::min();
  static constexpr char kGenerator[] = "nul\0inside and ünïcödé";
  d.generator = std::string(kGenerator, sizeof kGenerator - 1);
  d.build.tetgen_switches.clear();
  ASSERT_TRUE(validate_map_data(d).ok());
  const Result<MapData> back = decode_map(encode_map(d));
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  test::expect_map_data_eq(*back, d);
  EXPECT_TRUE(std::signbit(back->target_positions[10].y()));
}

// Names are file names, and Linux file names are bytes, not necessarily UTF-8: the writer
// replaces invalid bytes with '?' (proto3 strings must be UTF-8), so the map stays readable.
TEST_F(MapFileOnDisk, NonUtf8NamesAreSanitisedAndStayReadable) {
  MapData d = test::make_test_map();
  d.source_name = "st\xfchl.obj";
  const std::string path = (dir_ / "latin1.hoimap").string();
  ASSERT_TRUE(write_map_file(path, d).ok());
  const Result<MapData> back = read_map_file(path);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->source_name, "st?hl.obj");
  d.source_name = "stühl.obj";  // valid UTF-8 is kept as it is
  ASSERT_TRUE(write_map_file(path, d).ok());
  EXPECT_EQ(read_map_file(path)->source_name, "stühl.obj");
}

TEST_F(MapFileOnDisk, WriteReadRoundTrip) {
  const MapData d = test::make_test_map();
  const std::string path = (dir_ / "pair.hoimap").string();
  const Status w = write_map_file(path, d);
  ASSERT_TRUE(w.ok()) << w.to_string();
  const Result<MapData> back = read_map_file(path);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  test::expect_map_data_eq(*back, d);
  // The bytes on disk are encode_map's, and no temporary file is left behind.
  std::ifstream in(path, std::ios::binary);
  const std::string on_disk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(on_disk, encode_map(d));
  std::size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "pair.hoimap");
  }
  EXPECT_EQ(entries, 1u);
}

TEST_F(MapFileOnDisk, OverwriteReplacesTheFile) {
  const std::string path = (dir_ / "pair.hoimap").string();
  ASSERT_TRUE(write_map_file(path, test::make_test_map()).ok());
  const MapData second =
      test::make_test_map(test::floor_preserving_affine(), test::floor_preserving_shift(), true);
  ASSERT_TRUE(write_map_file(path, second).ok());
  const Result<MapData> back = read_map_file(path);
  ASSERT_TRUE(back.ok());
  test::expect_map_data_eq(*back, second);
  EXPECT_FALSE(fs::exists(dir_ / ".pair.hoimap.tmp"));
}

TEST_F(MapFileOnDisk, ReadErrors) {
  const std::string missing = (dir_ / "missing.hoimap").string();
  const Result<MapData> r = read_map_file(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(r.status().message(), HasSubstr(missing));

  // A corrupt file names its path in the message and keeps the data_loss code.
  const std::string path = (dir_ / "corrupt.hoimap").string();
  std::string bytes = encode_map(test::make_test_map());
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
  std::ofstream(path, std::ios::binary) << bytes;
  const Result<MapData> c = read_map_file(path);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(c.status().message(), HasSubstr(path + ": "));
  EXPECT_THAT(c.status().message(), HasSubstr("checksum"));

  const std::string empty = (dir_ / "empty.hoimap").string();
  std::ofstream(empty, std::ios::binary).flush();
  const Result<MapData> e = read_map_file(empty);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code(), StatusCode::kDataLoss);
}

TEST_F(MapFileOnDisk, WriteIntoMissingDirectoryFails) {
  const std::string path = (dir_ / "no" / "such" / "dir" / "pair.hoimap").string();
  const Status s = write_map_file(path, test::make_test_map());
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_THAT(s.message(), HasSubstr("cannot create"));
  EXPECT_FALSE(fs::exists(path));
}

// --- Malformed input -----------------------------------------------------------------------

TEST(MapFile, EveryTruncationIsRefused) {
  const std::string bytes = encode_map(test::make_test_map());
  for (std::size_t n = 0; n < kMapHeaderBytes; ++n) {
    expect_data_loss(decode_map(std::string_view(bytes).substr(0, n)), "shorter than the 56-byte");
  }
  for (std::size_t n = kMapHeaderBytes; n < kMapHeaderBytes + 200; ++n) {
    expect_data_loss(decode_map(std::string_view(bytes).substr(0, n)), "truncated?");
  }
  std::mt19937 rng(17);
  std::uniform_int_distribution<std::size_t> cut(0, bytes.size() - 1);
  for (int i = 0; i < 200; ++i) {
    const Result<MapData> r = decode_map(std::string_view(bytes).substr(0, cut(rng)));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
    EXPECT_FALSE(r.status().message().empty());
  }
  expect_data_loss(decode_map(std::string_view(bytes).substr(0, bytes.size() - 1)), "truncated?");
  expect_data_loss(decode_map(bytes + '\0'), "but the header says");
}

TEST(MapFile, EveryPayloadBitFlipFailsTheChecksum) {
  const std::string bytes = encode_map(test::make_test_map());
  for (std::size_t i = kMapHeaderBytes; i < bytes.size(); ++i) {
    std::string flipped = bytes;
    flipped[i] = static_cast<char>(flipped[i] ^ (1 << (i % 8)));
    const Result<MapData> r = decode_map(flipped);
    ASSERT_FALSE(r.ok()) << "byte " << i;
    EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
    EXPECT_THAT(r.status().message(), HasSubstr("checksum"));
  }
}

TEST(MapFile, EveryHeaderBitFlipIsRefused) {
  const std::string bytes = encode_map(test::make_test_map());
  for (std::size_t i = 0; i < kMapHeaderBytes; ++i) {
    if (i >= 12 && i < 16) continue;  // reserved: see ReservedHeaderBytesAreChecked
    for (int bit = 0; bit < 8; ++bit) {
      std::string flipped = bytes;
      flipped[i] = static_cast<char>(flipped[i] ^ (1 << bit));
      const Result<MapData> r = decode_map(flipped);
      ASSERT_FALSE(r.ok()) << "byte " << i << " bit " << bit;
      EXPECT_EQ(r.status().code(), StatusCode::kDataLoss);
      const std::string& m = r.status().message();
      if (i < 8) {
        EXPECT_THAT(m, HasSubstr("bad magic"));
      } else if (i < 12) {
        EXPECT_THAT(m, HasSubstr("format version"));
      } else if (i < 24) {
        EXPECT_TRUE(m.find("truncated?") != std::string::npos ||
                    m.find("exceeds the 1 GiB limit") != std::string::npos)
            << m;
      } else {
        EXPECT_THAT(m, HasSubstr("checksum"));
      }
    }
  }
}

TEST(MapFile, ReservedHeaderBytesAreChecked) {
  const std::string bytes = encode_map(test::make_test_map());
  for (std::size_t i = 12; i < 16; ++i) {
    std::string flipped = bytes;
    flipped[i] = static_cast<char>(flipped[i] ^ 0x01);
    EXPECT_FALSE(decode_map(flipped).ok()) << "byte " << i;
  }
}

TEST(MapFile, WrongVersionIsRefusedWithTheVersion) {
  const std::string bytes = encode_map(test::make_test_map());
  for (std::uint32_t version : {0u, 2u, 7u, 0xffffffffu}) {
    std::string other = bytes;
    write_le(&other, 8, version, 4);
    const Result<MapData> r = decode_map(other);
    expect_data_loss(r, ".hoimap format version " + std::to_string(version) + " is not supported");
    EXPECT_THAT(r.status().message(), HasSubstr("reads version 1"));
    EXPECT_THAT(r.status().message(), HasSubstr("rebuild"));
  }
  // The payload's own version must agree with the header's.
  hoi::v1::SpatialMapFile f = parse_payload(bytes);
  f.set_format_version(2);
  expect_data_loss(decode_map(frame_message(f)), "payload format version 2 disagrees");
}

TEST(MapFile, OversizedLengthIsRefusedBeforeReading) {
  std::string bytes = encode_map(test::make_test_map());
  write_le(&bytes, 16, kMaxMapPayloadBytes + 1, 8);
  expect_data_loss(decode_map(bytes), "exceeds the 1 GiB limit");
  write_le(&bytes, 16, ~0ull, 8);
  expect_data_loss(decode_map(bytes), "exceeds");
}

TEST(MapFile, BadMagic) {
  std::string bytes = encode_map(test::make_test_map());
  bytes[6] = '\n';  // "HOIMAP\n\n": a text-mode transfer would do this
  expect_data_loss(decode_map(bytes), "bad magic");
  expect_data_loss(decode_map(std::string(100, '\0')), "bad magic");
}

TEST(MapFile, ChecksummedGarbageIsRefused) {
  expect_data_loss(decode_map(frame(std::string(16, '\xff'))), "not a valid SpatialMapFile");
  // An empty payload parses as an empty message: version 0.
  expect_data_loss(decode_map(frame("")), "payload format version 0");
}

TEST(MapFile, MalformedPayloadFields) {
  const hoi::v1::SpatialMapFile good = parse_payload(encode_map(test::make_test_map()));
  {
    hoi::v1::SpatialMapFile f = good;
    f.add_source_positions(1.0);
    expect_data_loss(decode_map(frame_message(f)), "M1 has 193 coordinates, not a multiple of 3");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.mutable_inner_target_positions()->RemoveLast();
    expect_data_loss(decode_map(frame_message(f)), "I2 has 14 coordinates");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.add_tets(0);
    expect_data_loss(decode_map(frame_message(f)), "tets has 649 indices, not a multiple of 4");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.add_inner_triangles(0);
    expect_data_loss(decode_map(frame_message(f)), "inner triangles has 7 indices");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.set_tets(5, 0x80000000u);
    expect_data_loss(decode_map(frame_message(f)), "tets index 2147483648 is out of range");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.set_inner_triangles(0, 0xffffffffu);
    expect_data_loss(decode_map(frame_message(f)), "inner triangles index 4294967295");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.set_tets(9, 64);
    expect_data_loss(decode_map(frame_message(f)), "tet 2 has vertex index 64 outside 0..64");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.mutable_tet_regions()->pop_back();
    expect_data_loss(decode_map(frame_message(f)), "162 tets but 161 region entries");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    (*f.mutable_tet_regions())[4] = '\x03';
    expect_data_loss(decode_map(frame_message(f)), "tet 4 has an unknown region");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.mutable_vertex_flags()->push_back('\0');
    expect_data_loss(decode_map(frame_message(f)), "65 vertex flags");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.set_source_positions(7, std::numeric_limits<double>::quiet_NaN());
    expect_data_loss(decode_map(frame_message(f)), "M1 vertex 2 is not finite");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.mutable_parameters()->set_outer_radius_m(-1.0);
    expect_data_loss(decode_map(frame_message(f)), "outer ball");
  }
  {
    hoi::v1::SpatialMapFile f = good;
    f.clear_parameters();
    expect_data_loss(decode_map(frame_message(f)), "outer ball");
  }
  {
    // Swapping two indices of a tet inverts it in M1.
    hoi::v1::SpatialMapFile f = good;
    const std::uint32_t a = f.tets(40), b = f.tets(41);
    f.set_tets(40, b);
    f.set_tets(41, a);
    expect_data_loss(decode_map(frame_message(f)),
                     "tet 10 is degenerate or not positively oriented");
  }
}

TEST(MapFile, UnknownFieldsAreIgnored) {
  // Forward compatibility: a newer writer's extra field does not make the file unreadable.
  const MapData d = test::make_test_map();
  std::string payload = encode_map(d).substr(kMapHeaderBytes);
  payload += std::string("\xa0\x06\x2a", 3);  // field 100, varint 42
  const Result<MapData> r = decode_map(frame(payload));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  test::expect_map_data_eq(*r, d);
}

// Bounded, seeded mutation fuzzing. decode_map must never crash, and must either accept
// (then the data is valid) or refuse with data_loss and a message.
void check_decode(const std::string& bytes, int* accepted) {
  const Result<MapData> r = decode_map(bytes);
  if (r.ok()) {
    ++*accepted;
    ASSERT_TRUE(validate_map_data(*r).ok());
    const Result<std::shared_ptr<const SpatialMap>> m = SpatialMap::create(*r);
    ASSERT_TRUE(m.ok()) << m.status().to_string();
    (void)(*m)->map_point(Vec3(0.1, 0.2, 0.3));
  } else {
    ASSERT_EQ(r.status().code(), StatusCode::kDataLoss) << r.status().to_string();
    ASSERT_FALSE(r.status().message().empty());
  }
}

std::string mutate(std::string s, std::mt19937& rng, std::size_t first) {
  auto pick = [&](std::size_t lo, std::size_t hi) {
    return std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
  };
  const int count = static_cast<int>(pick(1, 3));
  for (int m = 0; m < count; ++m) {
    if (s.size() <= first + 1) break;
    const std::size_t pos = pick(first, s.size() - 1);
    switch (pick(0, 6)) {
      case 0:
        s[pos] = static_cast<char>(s[pos] ^ (1 << pick(0, 7)));
        break;
      case 1:
        s[pos] = static_cast<char>(pick(0, 255));
        break;
      case 2:
        s.resize(pos);
        break;
      case 3:
        s.insert(pos, pick(1, 8), static_cast<char>(pick(0, 255)));
        break;
      case 4:
        s.erase(pos, pick(1, 16));
        break;
      case 5:
        s.insert(pos, s.substr(pick(first, s.size() - 1), pick(1, 32)));
        break;
      default: {  // a plausible varint or length byte
        static constexpr unsigned char kInteresting[] = {0x00, 0x01, 0x7f, 0x80, 0xff, 0x0a, 0x12};
        s[pos] = static_cast<char>(kInteresting[pick(0, std::size(kInteresting) - 1)]);
        break;
      }
    }
  }
  return s;
}

TEST(MapFileFuzz, RawMutationsNeverCrash) {
  const google::protobuf::LogSilencer quiet;  // invalid UTF-8 in mutated strings is logged
  const std::string bytes = encode_map(test::make_test_map());
  std::mt19937 rng(0xC0FFEE);
  int accepted = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::string mutated = mutate(bytes, rng, 0);
    check_decode(mutated, &accepted);
    if (HasFatalFailure()) return;
  }
  // The checksum guards almost everything; only a no-op mutation could pass.
  EXPECT_LT(accepted, 50);
}

// Mutations of the payload with the header recomputed: the protobuf parser and the
// validator see the damage, not just the checksum.
TEST(MapFileFuzz, PayloadMutationsWithValidChecksumNeverCrash) {
  const google::protobuf::LogSilencer quiet;
  const std::string bytes = encode_map(test::make_test_map());
  std::mt19937 rng(0xBADF00D);
  int accepted = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::string mutated = reframe(mutate(bytes, rng, kMapHeaderBytes));
    check_decode(mutated, &accepted);
    if (HasFatalFailure()) return;
  }
  // Some mutations only touch values (a coordinate, a stat), which is a valid file.
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, 2000);
}

// --- JSON reports --------------------------------------------------------------------------

TEST(MapFileJson, StatsJsonRoundTripsThroughTheProto) {
  const MapData d = test::make_test_map();
  const std::string json = map_stats_json(d.stats);
  EXPECT_THAT(json, HasSubstr("\"inverted_tets_before\": 3"));
  EXPECT_THAT(json, HasSubstr("\"untangle_iterations\": 17"));
  EXPECT_THAT(json, HasSubstr("\"tetgen_s\": 1.5"));
  EXPECT_THAT(json, HasSubstr("\"inverted_tets_after\": 0"));  // zeros are printed too
  hoi::v1::MapStats p;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &p).ok());
  EXPECT_EQ(p.vertices(), 64u);
  EXPECT_EQ(p.tets(), 162u);
  EXPECT_EQ(p.min_jacobian_det_before(), -0.125);
  EXPECT_EQ(p.timings().total_s(), 2.0);
}

TEST(MapFileJson, SummaryHasHeaderAndNoGeometry) {
  const MapData d = test::make_test_map();
  const std::string json = map_summary_json(d);
  EXPECT_THAT(json, HasSubstr("\"format_version\": 1"));
  EXPECT_THAT(json, HasSubstr("\"tetgen_switches\": \"pq1.5a0.5YQ\""));
  EXPECT_THAT(json, HasSubstr("\"source_mesh_sha256\": \"" + d.source_mesh_sha256 + "\""));
  EXPECT_THAT(json, HasSubstr("\"generator\": \"hoi core tests 0.1\""));
  EXPECT_THAT(json, HasSubstr("\"outer_radius_m\": 10"));
  // Geometry fields are present only as empty lists.
  EXPECT_THAT(json, HasSubstr("\"source_positions\": []"));
  EXPECT_THAT(json, HasSubstr("\"tets\": []"));
  EXPECT_THAT(json, HasSubstr("\"tet_regions\": \"\""));
  hoi::v1::SpatialMapFile f;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &f).ok());
  EXPECT_EQ(f.stats().untangle_free_vertices(), 12u);
  EXPECT_EQ(f.source_positions_size(), 0);
}

}  // namespace
}  // namespace hoi::map
