// Shared by the libFuzzer targets (tests/fuzz): the one rule of every target
// is that bad input gives one of the project's located errors (a
// std::exception) and nothing else: no crash, no hang, no sanitizer report,
// and no giant allocation (bad_alloc / length_error are re-thrown so the
// fuzzer reports them as the bugs they are).
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <new>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace vgfuzz {

inline void expect_located_error_only(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::length_error&) {
    throw;
  } catch (const std::exception&) {
    // a refusal with a message: fine
  }
}

// A per-process scratch file for readers that take a path.
inline std::string scratch_path(const char* name) {
  return std::string("/tmp/vacgrasp_fuzz_") + std::to_string(::getpid()) + "_" + name;
}

inline void write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

}  // namespace vgfuzz
