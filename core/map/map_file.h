#pragma once
/// \file
/// The .hoimap file: a 56-byte header (magic, format version, payload length, SHA-256 of the
/// payload) and a protobuf hoi.v1.SpatialMapFile payload (proto/hoi/v1/map.proto). Reading
/// checks the header, the checksum and then every invariant of MapData, and fails with a
/// data_loss Status naming the problem; it never trusts a length before checking it.

#include <cstdint>
#include <string>
#include <string_view>

#include "core/map/map_data.h"

namespace hoi::v1 {
class MapStats;
}  // namespace hoi::v1

namespace hoi::map {

inline constexpr std::uint32_t kMapFormatVersion = 1;
inline constexpr std::size_t kMapHeaderBytes = 56;
/// Files larger than this are refused before reading (a 1M-tet map is ~100 MB).
inline constexpr std::uint64_t kMaxMapPayloadBytes = 1ull << 30;

/// Serializes to the on-disk byte layout.
std::string encode_map(const MapData& data);

/// Wraps a serialized hoi.v1.SpatialMapFile payload in the header (magic, version, length,
/// checksum). encode_map uses it; fuzzing uses it to reach the payload parser.
std::string frame_map_payload(std::string_view payload);

/// Parses and validates the on-disk byte layout.
Result<MapData> decode_map(std::string_view bytes);

/// Writes atomically: a temporary file in the same directory, fsync, rename, fsync of the
/// directory. Either the old file or the complete new one is there afterwards.
Status write_map_file(const std::string& path, const MapData& data);

Result<MapData> read_map_file(const std::string& path);

/// The stats as JSON (protobuf's JSON mapping of hoi.v1.MapStats, snake_case keys).
std::string map_stats_json(const MapStats& stats);

/// Fills `out`, the protobuf form of `stats`, for reports that embed them (the pair report).
void map_stats_to_proto(const MapStats& stats, hoi::v1::MapStats* out);

/// Header, build parameters, hashes and stats as JSON (no geometry).
std::string map_summary_json(const MapData& data);

}  // namespace hoi::map
