// Fuzz target: room.yaml parsing never crashes; it accepts or names an error.
#include <string_view>

#include "server/config.h"
#include "tests/fuzz/fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto r = hoi::srv::parse_room_config(std::string_view(reinterpret_cast<const char*>(data), size),
                                       "/tmp", "fuzz.yaml", /*check_files=*/false);
  if (!r.ok() && r.status().message().empty()) __builtin_trap();
  return 0;
}

std::vector<std::string> hoi_fuzz_seeds() {
  return {
      hoi::srv::embedded_default_config("/tmp/store"),
      "room: lab\nlisten: {ingest_tcp: '127.0.0.1:0', http: ''}\nthreads: {io: 2}\n"
      "objects:\n  - id: c\n    room_from_object: {position: [1, 0, 2], yaw_deg: 90}\n"
      "pairs:\n  - {id: p, map: m.hoimap, target_object: c, preset: bike, follow: 0.5}\n"
      "performers:\n  - {name: a, pair: p}\nlimits: {max_connections: 3, idle_timeout_s: 2.5}\n",
      "inputs:\n  vmc:\n    host: 127.0.0.1\n    port: 39540\n    performers:\n"
      "      - {name: phone, address: 192.168.1.20, port: 39539}\n"
      "outputs:\n  vmc:\n    - {host: '::1', port: 39539, performer: phone}\n",
  };
}
