#include "core/map/map_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/common/errno_text.h"
#include "core/common/sha256.h"
#include "core/common/utf8.h"
#include "hoi/v1/map.pb.h"
#include "proto/json_text.h"

namespace hoi::map {
namespace {

Status io_error(StatusCode code, const char* what, const std::string& path,
                const std::string& why) {
  std::string msg = what;
  msg += path;
  msg += ": ";
  msg += why;
  return Status(code, std::move(msg));
}

constexpr char kMagic[8] = {'H', 'O', 'I', 'M', 'A', 'P', '\r', '\n'};

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint64_t get_le(std::string_view s, std::size_t offset, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    v |= static_cast<std::uint64_t>(
             static_cast<unsigned char>(s[offset + static_cast<std::size_t>(i)]))
         << (8 * i);
  }
  return v;
}

template <typename Field>
void put_positions(const std::vector<Vec3>& v, Field* out) {
  out->Reserve(static_cast<int>(3 * v.size()));
  for (const Vec3& p : v) {
    out->Add(p.x());
    out->Add(p.y());
    out->Add(p.z());
  }
}

template <typename Field>
Status get_positions(const Field& in, const char* what, std::vector<Vec3>* out) {
  if (in.size() % 3 != 0) {
    return data_loss(std::string(what) + " has " + std::to_string(in.size()) +
                     " coordinates, not a multiple of 3");
  }
  out->resize(static_cast<std::size_t>(in.size() / 3));
  for (int i = 0; i < in.size() / 3; ++i) {
    (*out)[static_cast<std::size_t>(i)] = Vec3(in.Get(3 * i), in.Get(3 * i + 1), in.Get(3 * i + 2));
  }
  return {};
}

template <std::size_t N, typename Field>
Status get_indices(const Field& in, const char* what,
                   std::vector<std::array<std::int32_t, N>>* out) {
  if (in.size() % static_cast<int>(N) != 0) {
    return data_loss(std::string(what) + " has " + std::to_string(in.size()) +
                     " indices, not a multiple of " + std::to_string(N));
  }
  out->resize(static_cast<std::size_t>(in.size()) / N);
  for (std::size_t i = 0; i < out->size(); ++i) {
    for (std::size_t k = 0; k < N; ++k) {
      const std::uint32_t v = in.Get(static_cast<int>(N * i + k));
      if (v > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max())) {
        return data_loss(std::string(what) + " index " + std::to_string(v) + " is out of range");
      }
      (*out)[i][k] = static_cast<std::int32_t>(v);
    }
  }
  return {};
}

void stats_to_proto(const MapStats& s, hoi::v1::MapStats* p) {
  p->set_vertices(s.vertices);
  p->set_tets(s.tets);
  p->set_inner_vertices(s.inner_vertices);
  p->set_inner_triangles(s.inner_triangles);
  p->set_interior_tets(s.interior_tets);
  p->set_floor_vertices(s.floor_vertices);
  p->set_outer_vertices(s.outer_vertices);
  p->set_inverted_tets_before(s.inverted_tets_before);
  p->set_inverted_tets_after(s.inverted_tets_after);
  p->set_min_jacobian_det_before(s.min_jacobian_det_before);
  p->set_min_jacobian_det(s.min_jacobian_det);
  p->set_untangle_iterations(s.untangle_iterations);
  p->set_untangle_free_vertices(s.untangle_free_vertices);
  auto* t = p->mutable_timings();
  t->set_tetgen_s(s.timings.tetgen_s);
  t->set_solve_s(s.timings.solve_s);
  t->set_untangle_s(s.timings.untangle_s);
  t->set_total_s(s.timings.total_s);
}

MapStats stats_from_proto(const hoi::v1::MapStats& p) {
  MapStats s;
  s.vertices = p.vertices();
  s.tets = p.tets();
  s.inner_vertices = p.inner_vertices();
  s.inner_triangles = p.inner_triangles();
  s.interior_tets = p.interior_tets();
  s.floor_vertices = p.floor_vertices();
  s.outer_vertices = p.outer_vertices();
  s.inverted_tets_before = p.inverted_tets_before();
  s.inverted_tets_after = p.inverted_tets_after();
  s.min_jacobian_det_before = p.min_jacobian_det_before();
  s.min_jacobian_det = p.min_jacobian_det();
  s.untangle_iterations = p.untangle_iterations();
  s.untangle_free_vertices = p.untangle_free_vertices();
  s.timings = {p.timings().tetgen_s(), p.timings().solve_s(), p.timings().untangle_s(),
               p.timings().total_s()};
  return s;
}

void header_to_proto(const MapData& d, hoi::v1::SpatialMapFile* f) {
  f->set_format_version(kMapFormatVersion);
  f->set_generator(utf8_sanitized(d.generator));
  f->set_source_name(utf8_sanitized(d.source_name));
  f->set_target_name(utf8_sanitized(d.target_name));
  f->set_source_mesh_sha256(utf8_sanitized(d.source_mesh_sha256));
  f->set_target_mesh_sha256(utf8_sanitized(d.target_mesh_sha256));
  auto* b = f->mutable_parameters();
  b->set_floor_mode(d.build.floor_mode);
  b->set_center_x_m(d.build.center.x());
  b->set_center_y_m(d.build.center.y());
  b->set_center_z_m(d.build.center.z());
  b->set_outer_radius_m(d.build.outer_radius_m);
  b->set_max_tet_volume_m3(d.build.max_tet_volume_m3);
  b->set_radius_edge_ratio(d.build.radius_edge_ratio);
  b->set_outer_edge_m(d.build.outer_edge_m);
  b->set_tetgen_switches(utf8_sanitized(d.build.tetgen_switches));
  stats_to_proto(d.stats, f->mutable_stats());
}

std::string to_json(const google::protobuf::Message& m) { return proto::report_json(m); }

void field_to_proto(const geo::DistanceGrid& g, hoi::v1::DistanceGrid* p) {
  p->set_origin_x_m(g.origin.x());
  p->set_origin_y_m(g.origin.y());
  p->set_origin_z_m(g.origin.z());
  p->set_cell_m(g.cell_m);
  p->set_points_x(static_cast<std::uint32_t>(g.points.x()));
  p->set_points_y(static_cast<std::uint32_t>(g.points.y()));
  p->set_points_z(static_cast<std::uint32_t>(g.points.z()));
  p->mutable_values()->Add(g.values.begin(), g.values.end());
}

Status field_from_proto(const hoi::v1::DistanceGrid& p, const char* what, geo::DistanceGrid* g) {
  if (p.values_size() == 0) return {};
  if (p.points_x() > 4096 || p.points_y() > 4096 || p.points_z() > 4096) {
    return data_loss(std::string(what) + ": more than 4096 points on an axis");
  }
  g->origin = Vec3(p.origin_x_m(), p.origin_y_m(), p.origin_z_m());
  g->cell_m = p.cell_m();
  g->points = Eigen::Vector3i(static_cast<int>(p.points_x()), static_cast<int>(p.points_y()),
                              static_cast<int>(p.points_z()));
  g->values.assign(p.values().begin(), p.values().end());
  return {};  // counts and values: validate_map_data
}

}  // namespace

std::string encode_map(const MapData& d) {
  hoi::v1::SpatialMapFile f;
  header_to_proto(d, &f);
  put_positions(d.inner_source_positions, f.mutable_inner_source_positions());
  put_positions(d.inner_target_positions, f.mutable_inner_target_positions());
  put_positions(d.source_positions, f.mutable_source_positions());
  put_positions(d.target_positions, f.mutable_target_positions());
  f.mutable_inner_triangles()->Reserve(static_cast<int>(3 * d.inner_triangles.size()));
  for (const auto& t : d.inner_triangles) {
    for (std::int32_t v : t) f.add_inner_triangles(static_cast<std::uint32_t>(v));
  }
  f.mutable_tets()->Reserve(static_cast<int>(4 * d.tets.size()));
  for (const auto& t : d.tets) {
    for (std::int32_t v : t) f.add_tets(static_cast<std::uint32_t>(v));
  }
  std::string* regions = f.mutable_tet_regions();
  regions->resize(d.tet_regions.size());
  for (std::size_t i = 0; i < d.tet_regions.size(); ++i) {
    (*regions)[i] = static_cast<char>(d.tet_regions[i]);
  }
  f.set_vertex_flags(std::string(d.vertex_flags.begin(), d.vertex_flags.end()));
  if (!d.source_field.empty()) field_to_proto(d.source_field, f.mutable_source_field());
  if (!d.target_field.empty()) field_to_proto(d.target_field, f.mutable_target_field());

  std::string payload;
  HOI_CHECK(f.SerializeToString(&payload));
  return frame_map_payload(payload);
}

std::string frame_map_payload(std::string_view payload) {
  std::string out(kMagic, sizeof kMagic);
  put_u32(out, kMapFormatVersion);
  put_u32(out, 0);
  put_u64(out, payload.size());
  const Sha256Digest digest = sha256(payload);
  out.append(reinterpret_cast<const char*>(digest.data()), digest.size());
  HOI_CHECK(out.size() == kMapHeaderBytes);
  out += payload;
  return out;
}

Result<MapData> decode_map(std::string_view bytes) {
  if (bytes.size() < kMapHeaderBytes) {
    return data_loss("file is " + std::to_string(bytes.size()) +
                     " bytes, shorter than the 56-byte .hoimap header (truncated?)");
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    return data_loss("not a .hoimap file (bad magic)");
  }
  const auto version = static_cast<std::uint32_t>(get_le(bytes, 8, 4));
  if (version != kMapFormatVersion) {
    return data_loss(".hoimap format version " + std::to_string(version) +
                     " is not supported (this build reads version " +
                     std::to_string(kMapFormatVersion) + "); rebuild the map");
  }
  if (get_le(bytes, 12, 4) != 0)
    return data_loss("reserved header bytes are not zero: the file is corrupt");
  const std::uint64_t length = get_le(bytes, 16, 8);
  if (length > kMaxMapPayloadBytes) {
    return data_loss("payload length " + std::to_string(length) + " exceeds the 1 GiB limit");
  }
  if (bytes.size() - kMapHeaderBytes != length) {
    return data_loss("payload is " + std::to_string(bytes.size() - kMapHeaderBytes) +
                     " bytes but the header says " + std::to_string(length) + " (truncated?)");
  }
  const std::string_view payload = bytes.substr(kMapHeaderBytes);
  const Sha256Digest digest = sha256(payload);
  if (std::memcmp(digest.data(), bytes.data() + 24, digest.size()) != 0) {
    return data_loss("payload checksum mismatch: the file is corrupt");
  }
  hoi::v1::SpatialMapFile f;
  if (!f.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    return data_loss("payload is not a valid SpatialMapFile message");
  }
  if (f.format_version() != kMapFormatVersion) {
    return data_loss("payload format version " + std::to_string(f.format_version()) +
                     " disagrees with the header");
  }
  MapData d;
  d.generator = f.generator();
  d.source_name = f.source_name();
  d.target_name = f.target_name();
  d.source_mesh_sha256 = f.source_mesh_sha256();
  d.target_mesh_sha256 = f.target_mesh_sha256();
  const auto& b = f.parameters();
  d.build.floor_mode = b.floor_mode();
  d.build.center = Vec3(b.center_x_m(), b.center_y_m(), b.center_z_m());
  d.build.outer_radius_m = b.outer_radius_m();
  d.build.max_tet_volume_m3 = b.max_tet_volume_m3();
  d.build.radius_edge_ratio = b.radius_edge_ratio();
  d.build.outer_edge_m = b.outer_edge_m();
  d.build.tetgen_switches = b.tetgen_switches();
  d.stats = stats_from_proto(f.stats());
  HOI_RETURN_IF_ERROR(get_positions(f.inner_source_positions(), "I1", &d.inner_source_positions));
  HOI_RETURN_IF_ERROR(get_positions(f.inner_target_positions(), "I2", &d.inner_target_positions));
  HOI_RETURN_IF_ERROR(get_positions(f.source_positions(), "M1", &d.source_positions));
  HOI_RETURN_IF_ERROR(get_positions(f.target_positions(), "M2", &d.target_positions));
  HOI_RETURN_IF_ERROR(get_indices<3>(f.inner_triangles(), "inner triangles", &d.inner_triangles));
  HOI_RETURN_IF_ERROR(get_indices<4>(f.tets(), "tets", &d.tets));
  d.tet_regions.resize(f.tet_regions().size());
  for (std::size_t i = 0; i < d.tet_regions.size(); ++i) {
    d.tet_regions[i] = static_cast<Region>(static_cast<unsigned char>(f.tet_regions()[i]));
  }
  d.vertex_flags.assign(f.vertex_flags().begin(), f.vertex_flags().end());
  HOI_RETURN_IF_ERROR(
      field_from_proto(f.source_field(), "the source's distance field", &d.source_field));
  HOI_RETURN_IF_ERROR(
      field_from_proto(f.target_field(), "the target's distance field", &d.target_field));
  HOI_RETURN_IF_ERROR(validate_map_data(d));
  return d;
}

Status write_map_file(const std::string& path, const MapData& data) {
  const std::string bytes = encode_map(data);
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string tmp = (dir / ("." + target.filename().string() + ".tmp")).string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return Status(StatusCode::kUnavailable, "cannot create " + tmp + ": " + errno_text(errno));
  }
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string err = errno_text(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return io_error(StatusCode::kResourceExhausted, "cannot write ", tmp, err);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string err = errno_text(errno);
    ::unlink(tmp.c_str());
    return Status(StatusCode::kResourceExhausted, "cannot flush " + tmp + ": " + err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = errno_text(errno);
    ::unlink(tmp.c_str());
    return Status(StatusCode::kUnavailable, "cannot rename to " + path + ": " + err);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
  return {};
}

Result<MapData> read_map_file(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return not_found("cannot open map file " + path + ": " + ec.message());
  if (size > kMaxMapPayloadBytes + kMapHeaderBytes) {
    return data_loss(path + ": " + std::to_string(size) + " bytes exceeds the map size limit");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found("cannot open map file " + path);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) {
    return data_loss(path + ": short read");
  }
  Result<MapData> r = decode_map(bytes);
  if (!r.ok()) return r.status().with_context(path);
  return r;
}

std::string map_stats_json(const MapStats& stats) {
  hoi::v1::MapStats p;
  stats_to_proto(stats, &p);
  return to_json(p);
}

void map_stats_to_proto(const MapStats& stats, hoi::v1::MapStats* out) {
  stats_to_proto(stats, out);
}

std::string map_summary_json(const MapData& data) {
  hoi::v1::SpatialMapFile f;
  header_to_proto(data, &f);
  return to_json(f);
}

}  // namespace hoi::map
