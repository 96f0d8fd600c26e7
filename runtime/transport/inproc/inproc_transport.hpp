// `dds: {middleware: inproc}`: writers and readers of one process meet by topic
// name, with no network and no DDS. The bytes a writer writes are the bytes
// every matched reader gets (CDR with its encapsulation header), so components,
// recorders and codecs behave as over DDS. One Transport instance is one bus:
// two instances (two Runtimes) never see each other, and other processes
// (`vacgrasp topic`, `vacgrasp record`) cannot see an inproc graph at all.
//
// Matching follows DDS's requested-vs-offered rules: a reliable reader needs a
// reliable writer, a transient_local reader a transient_local writer.
// A transient_local writer keeps its last `depth` samples (5000 under keep_all,
// as the vendor transports)
// and hands them to each transient_local reader that matches later, before any
// newer sample. Creating an endpoint whose type differs from the type of the
// topic's existing endpoints throws std::runtime_error naming both types.
//
// Threading: writes may come from any thread, concurrently. A reader's handler
// runs on the writing thread, one call at a time per reader; destroying a
// reader waits for a running call of its handler, and no call starts after the
// destructor returned. Every endpoint must be destroyed before its Transport.
// Not installed: the runtime makes it through make_transport().
#pragma once

#include <memory>

#include <vacgrasp/runtime/transport.hpp>

namespace vacgrasp {

std::unique_ptr<Transport> make_inproc_transport(const TransportConfig& config);

}  // namespace vacgrasp
