// Standalone fuzz driver (no libFuzzer): mutates the target's seeds with byte flips,
// insertions, deletions, truncations and splices, deterministically from a seed, for a
// bounded number of iterations, and feeds every input to the target. A crash, sanitizer
// report or HOI_CHECK failure fails the ctest.
//   fuzz_x [iterations=20000] [seed=1]
//   fuzz_x --write-seeds DIR    writes the seeds as files (the libFuzzer seed corpus)
#include "tests/fuzz/fuzz_driver.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--write-seeds") == 0) {
    int i = 0;
    for (const std::string& s : hoi_fuzz_seeds()) {
      std::ofstream(std::string(argv[2]) + "/seed-" + std::to_string(i++), std::ios::binary) << s;
    }
    std::printf("%d seeds written to %s\n", i, argv[2]);
    return 0;
  }
  const long iterations = argc > 1 ? std::atol(argv[1]) : 20000;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atol(argv[2])) : 1u;
  std::mt19937_64 rng(seed);
  const std::vector<std::string> seeds = hoi_fuzz_seeds();
  if (seeds.empty()) {
    std::fprintf(stderr, "no seeds\n");
    return 1;
  }
  for (const std::string& s : seeds) {
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  }
  std::uniform_int_distribution<int> op_dist(0, 5);
  for (long it = 0; it < iterations; ++it) {
    std::string input = seeds[rng() % seeds.size()];
    const int n_ops = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < n_ops; ++k) {
      const std::size_t pos = input.empty() ? 0 : rng() % input.size();
      switch (op_dist(rng)) {
        case 0:  // flip a bit
          if (!input.empty()) input[pos] = static_cast<char>(input[pos] ^ (1 << (rng() % 8)));
          break;
        case 1:  // random byte
          if (!input.empty()) input[pos] = static_cast<char>(rng());
          break;
        case 2:  // insert bytes
          input.insert(pos, std::string(1 + rng() % 8, static_cast<char>(rng())));
          break;
        case 3:  // erase bytes
          if (!input.empty()) input.erase(pos, 1 + rng() % 16);
          break;
        case 4:  // truncate
          input.resize(pos);
          break;
        default: {  // splice from another seed
          const std::string& other = seeds[rng() % seeds.size()];
          if (!other.empty()) {
            const std::size_t from = rng() % other.size();
            input.replace(pos, rng() % 32, other.substr(from, 1 + rng() % 64));
          }
        }
      }
    }
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
  }
  std::printf("fuzz: %ld mutated inputs, no crash\n", iterations);
  return 0;
}
