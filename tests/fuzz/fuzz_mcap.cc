// The MCAP reader (indexed and streamed) and recovery (libs/mcap). The
// property checked beyond "no crash": whatever recover_file writes passes
// verify_file (issue 14 item 13).
#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/mcap/verify.hpp>

#include <cstdio>

#include "fuzz_support.hpp"

namespace mcap = vacgrasp::mcap;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string in = vgfuzz::scratch_path("in.mcap"), out = vgfuzz::scratch_path("out.mcap");
  vgfuzz::write_file(in, data, size);
  vgfuzz::expect_located_error_only([&] {
    const mcap::Reader reader(in);
    auto it = reader.messages();
    mcap::Message m;
    while (it.next(m)) {
    }
    for (const auto& a : reader.attachment_indexes()) reader.read_attachment(a);
    for (const auto& md : reader.metadata_indexes()) reader.read_metadata(md);
  });
  vgfuzz::expect_located_error_only([&] { mcap::scan_file(in, {}, /*tolerant=*/true); });
  bool recovered = false;
  vgfuzz::expect_located_error_only([&] {
    mcap::recover_file(in, out);
    recovered = true;
  });
  if (recovered) {
    try {
      mcap::verify_file(out);
    } catch (const mcap::McapError& e) {
      std::fprintf(stderr, "recover wrote a file that verify rejects: %s\n", e.what());
      std::abort();
    }
  }
  std::remove(out.c_str());
  return 0;
}
