#pragma once
// What the libFuzzer targets share: the property check that ends a run with the input that broke
// it, the repository's folder, and a private folder for the files a reader needs on disk.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace skein::fuzz {

// A property of an accepted input that does not hold: abort, so that libFuzzer keeps the input.
#define SKEIN_FUZZ_REQUIRE(cond, what)                                              \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "skein fuzz: accepted input breaks: %s (%s)\n", (what), #cond); \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)

inline void requireFinite(double v, const char* what) { SKEIN_FUZZ_REQUIRE(std::isfinite(v), what); }

inline std::filesystem::path sourceDir() { return SKEIN_SOURCE_DIR; }

// /dev/shm when there is one (an input is written once per run), else the temporary folder;
// removed when the fuzzer exits.
inline std::filesystem::path scratchDir(const std::string& name) {
  struct Scratch {
    std::filesystem::path dir;
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  std::error_code ec;
  const std::filesystem::path base =
      std::filesystem::is_directory("/dev/shm", ec) ? "/dev/shm" : std::filesystem::temp_directory_path();
  static Scratch scratch{base / ("skein-fuzz-" + name + "-" + std::to_string(::getpid()))};
  std::filesystem::create_directories(scratch.dir);
  return scratch.dir;
}

inline void writeFile(const std::filesystem::path& p, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace skein::fuzz
