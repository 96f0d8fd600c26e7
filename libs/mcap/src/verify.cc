#include <vacgrasp/mcap/verify.hpp>

#include <map>

#include <vacgrasp/cdr/cdr.hpp>

namespace vacgrasp::mcap {

ChannelDecoder make_decoder(const Schema* schema, const Channel& channel) {
  ChannelDecoder d;
  if (!schema) {
    d.problem = "channel has no schema";
    return d;
  }
  if (schema->encoding != "omgidl" || channel.message_encoding != "cdr") {
    d.problem = "schema encoding '" + schema->encoding + "' / message encoding '" + channel.message_encoding +
                "' is not omgidl/cdr";
    return d;
  }
  d.checkable = true;
  try {
    d.defs = std::make_shared<idl::Definitions>(idl::Definitions::parse(schema->data, "schema " + schema->name));
    d.root = d.defs->find_struct(schema->name);
    if (!d.root) d.problem = "schema text does not define struct '" + schema->name + "'";
  } catch (const idl::IdlError& e) {
    d.problem = e.what();
  }
  return d;
}

VerifyReport verify_file(const std::string& path) {
  const Reader reader(path);  // checks the summary CRC and indexes
  std::map<std::uint16_t, ChannelDecoder> decoders;
  // Every channel's schema, whether or not it has messages: an omgidl schema
  // that does not parse is damage, not "not decoded".
  for (const auto& [id, c] : reader.channels()) {
    ChannelDecoder d = make_decoder(reader, c);
    if (d.checkable && !d.root)
      throw McapError(path + ": channel '" + c.topic + "': its omgidl schema does not parse: " + d.problem);
    decoders.emplace(id, std::move(d));
  }
  VerifyReport report;
  ScanCallbacks cb;
  cb.on_message = [&](const Message& m) {
    ++report.messages;
    auto d = decoders.find(m.channel_id);
    if (d == decoders.end()) {
      // A channel of the data section that the Reader did not list.
      throw McapError(path + ": message " + std::to_string(report.messages - 1) + " on channel " +
                      std::to_string(m.channel_id) + " that the summary does not list");
    }
    if (!d->second.root) return;
    try {
      cdr::count_values(*d->second.root, m.data.data(), m.data.size());
      ++report.decoded;
    } catch (const cdr::CdrError& e) {
      throw McapError(path + ": message " + std::to_string(report.messages - 1) + " on '" +
                      reader.channels().at(m.channel_id).topic + "' does not decode: " + e.what());
    }
  };
  scan_file(path, cb, /*tolerant=*/false);
  if (reader.statistics() && reader.statistics()->message_count != report.messages)
    throw McapError(path + ": statistics say " + std::to_string(reader.statistics()->message_count) +
                    " messages, the data section holds " + std::to_string(report.messages));
  return report;
}

}  // namespace vacgrasp::mcap
