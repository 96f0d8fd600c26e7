// The strict check of a recording (`vacgrasp bag verify`) and the per-channel
// decoders it uses: CRCs and indexes (Reader), every record (strict scan),
// the statistics' message count, every omgidl schema parses and defines its
// struct, every CDR message decodes against it. `bag recover` writes only
// what passes this check.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <vacgrasp/cdr/idl.hpp>
#include <vacgrasp/mcap/reader.hpp>

namespace vacgrasp::mcap {

// A decoder for one channel, when its schema is omgidl + cdr.
struct ChannelDecoder {
  std::shared_ptr<idl::Definitions> defs;
  const idl::StructDef* root = nullptr;
  std::string problem;     // why there is no root
  bool checkable = false;  // omgidl + cdr: a root is expected (its absence is an error)
};

ChannelDecoder make_decoder(const Schema* schema, const Channel& channel);
inline ChannelDecoder make_decoder(const Reader& reader, const Channel& channel) {
  return make_decoder(reader.schema_of(channel), channel);
}

struct VerifyReport {
  std::uint64_t messages = 0;
  std::uint64_t decoded = 0;  // against their omgidl schema
};

// Throws McapError at the first problem, naming the file and what is wrong.
VerifyReport verify_file(const std::string& path);

}  // namespace vacgrasp::mcap
