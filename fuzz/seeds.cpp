// The --seeds mode of every fuzz target: `fuzz_<name> --seeds=DIR` writes the target's
// seed inputs (planview_fuzz_seeds) to DIR/seed-000, seed-001, ... and exits; any other
// command line goes to libFuzzer. Each seed also runs through the target once, so that a
// seed which fails an oracle stops the run here rather than in the fuzzing loop.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "seeds.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int write_seeds(const std::string& dir) {
  planview_fuzz::Seeds seeds;
  planview_fuzz_seeds(seeds);
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const auto& bytes = seeds[i].bytes();
    LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    char name[32];
    std::snprintf(name, sizeof name, "/seed-%03zu", i);
    const std::string path = dir + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f) != 0) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      return 1;
    }
  }
  std::printf("wrote %zu seeds to %s\n", seeds.size(), dir.c_str());
  return 0;
}

}  // namespace

// libFuzzer calls this before it parses its own flags.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  constexpr const char* flag = "--seeds=";
  for (int i = 1; i < *argc; ++i)
    if (std::strncmp((*argv)[i], flag, std::strlen(flag)) == 0) std::exit(write_seeds((*argv)[i] + std::strlen(flag)));
  return 0;
}
