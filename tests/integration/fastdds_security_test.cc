// DDS-Security with Fast DDS's builtin plugins (PKI-DH, Access-Permissions,
// AES-GCM-GMAC), configured by the graph's `dds.security` block. The PKI is
// made at run time by deploy/security/make-test-certs.sh (openssl) in a
// per-test folder. Real participants, loopback only, private domains 187-190.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>

#include <vacgrasp/runtime/graph.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include "test_support.hpp"

using namespace vacgrasp;
using vacgrasp::testing::TempDir;

namespace {

using Clock = std::chrono::steady_clock;

bool openssl_available() { return std::system("command -v openssl >/dev/null 2>&1") == 0; }

// Makes a CA, one identity per name, governance and permissions in `dir`.
// Returns "" on success, else what went wrong.
std::string make_test_pki(const TempDir& dir, const std::vector<std::string>& names) {
  if (!openssl_available()) return "the openssl command is missing (deploy/apt-packages.txt lists it)";
  std::string command = std::string("sh ") + VACGRASP_SOURCE_DIR + "/deploy/security/make-test-certs.sh '" +
                        dir.path().string() + "'";
  for (const auto& n : names) command += " " + n;
  command += " >'" + dir.file("make-test-certs.log") + "' 2>&1";
  if (std::system(command.c_str()) != 0) {
    return "make-test-certs.sh failed: " + vacgrasp::testing::read_file(dir.file("make-test-certs.log"));
  }
  return "";
}

SecurityConfig security_for(const TempDir& dir, const std::string& name) {
  SecurityConfig s;
  s.identity_ca = dir.file("ca.pem");
  s.identity_certificate = dir.file(name + ".pem");
  s.private_key = dir.file(name + ".key");
  s.permissions_ca = dir.file("ca.pem");
  s.governance = dir.file("governance.p7s");
  s.permissions = dir.file("permissions.p7s");
  return s;
}

TransportConfig loopback(int domain_id, const std::string& participant_name) {
  TransportConfig c;
  c.middleware = "fastdds";
  c.domain_id = domain_id;
  c.interfaces = {"127.0.0.1"};
  c.initial_peers = {"127.0.0.1"};
  c.shared_memory = false;  // over UDP, as between hosts
  c.participant_name = participant_name;
  return c;
}

// A sample with every byte value, behind a CDR little-endian encapsulation header.
std::vector<std::uint8_t> test_sample() {
  std::vector<std::uint8_t> cdr = {0, 1, 0, 0};
  for (int i = 0; i < 256; ++i) cdr.push_back(static_cast<std::uint8_t>(i));
  return cdr;
}

struct Inbox {
  std::mutex mutex;
  std::vector<std::vector<std::uint8_t>> samples;
  SampleHandler handler() {
    return [this](RawSample&& s) {
      std::lock_guard<std::mutex> lock(mutex);
      samples.push_back(std::move(s.cdr));
    };
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lock(mutex);
    return samples.size();
  }
};

template <typename Predicate>
bool wait_for(Predicate done, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!done() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

// A fresh PKI in a per-test folder and two secure participants (identities
// node_a, node_b) on `domain_id`; `pki_error` says why when it could not be made.
struct SecurePair {
  SecurePair(const std::string& folder, int domain_id) : dir(folder), pki_error(make_test_pki(dir, {"node_a", "node_b"})) {
    if (!pki_error.empty()) return;
    TransportConfig a = loopback(domain_id, "secure-a");
    a.security = security_for(dir, "node_a");
    TransportConfig b = loopback(domain_id, "secure-b");
    b.security = security_for(dir, "node_b");
    writer_side = make_transport(a);
    reader_side = make_transport(b);
  }
  TempDir dir;
  std::string pki_error;
  std::unique_ptr<Transport> writer_side;
  std::unique_ptr<Transport> reader_side;
};

TEST(FastDdsSecurity, TwoSecureParticipantsExchangeASampleByteIdentically) {
  const SecurePair pair("security_pair", 187);
  ASSERT_EQ(pair.pki_error, "");
  Transport& writer_side = *pair.writer_side;
  Transport& reader_side = *pair.reader_side;
  QosSpec qos;
  Inbox inbox;
  auto reader = reader_side.create_reader("/secure/probe", "vg::VacuumStatus", qos, inbox.handler());
  auto writer = writer_side.create_writer("/secure/probe", "vg::VacuumStatus", qos);
  ASSERT_TRUE(wait_for([&] { return writer->matched_readers() > 0; }, std::chrono::seconds(15)))
      << "the two secure participants did not match in 15 s (authentication or access control failed)";
  const auto sample = test_sample();
  writer->write(sample);
  ASSERT_TRUE(wait_for([&] { return inbox.count() > 0; }, std::chrono::seconds(5)));
  std::lock_guard<std::mutex> lock(inbox.mutex);
  EXPECT_EQ(inbox.samples.front(), sample);
}

TEST(FastDdsSecurity, NonSecureParticipantDoesNotReceiveTheSecureTopic) {
  const SecurePair pair("security_outsider", 188);
  ASSERT_EQ(pair.pki_error, "");
  Transport& writer_side = *pair.writer_side;
  Transport& reader_side = *pair.reader_side;
  auto outsider = make_transport(loopback(188, "plain"));
  QosSpec qos;
  Inbox secure_inbox;
  Inbox outsider_inbox;
  auto secure_reader = reader_side.create_reader("/secure/probe", "vg::VacuumStatus", qos, secure_inbox.handler());
  auto outsider_reader =
      outsider->create_reader("/secure/probe", "vg::VacuumStatus", qos, outsider_inbox.handler());
  auto writer = writer_side.create_writer("/secure/probe", "vg::VacuumStatus", qos);
  ASSERT_TRUE(wait_for([&] { return writer->matched_readers() > 0; }, std::chrono::seconds(15)));
  // Keep writing for 2 s after the secure pair matched: the outsider would
  // have had ample time to discover and match the writer if it could.
  const auto sample = test_sample();
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (Clock::now() < until) {
    writer->write(sample);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_GT(secure_inbox.count(), 0u) << "the secure reader must receive (else this test proves nothing)";
  EXPECT_EQ(writer->matched_readers(), 1) << "only the secure reader may match";
  EXPECT_EQ(outsider_reader->matched_writers(), 0);
  EXPECT_EQ(outsider_inbox.count(), 0u);
}

// An HMI gets a read-only identity (make-test-certs.sh NAME:readonly: its
// permissions allow subscribing to every topic and publishing none). It
// receives the cell's topics; a writer it makes is refused by its own access
// control or, if created, never matched by the secure graph, while a full
// identity's writer on the same topic is (the control). Domain 79.
TEST(FastDdsSecurity, AReadOnlyHmiIdentityReceivesTheCellsTopicsAndItsWriterIsNeverMatched) {
  TempDir dir("security_hmi");
  ASSERT_EQ(make_test_pki(dir, {"node_a", "node_b", "hmi:readonly"}), "");
  TransportConfig a = loopback(79, "cell");
  a.security = security_for(dir, "node_a");
  TransportConfig b = loopback(79, "controller");
  b.security = security_for(dir, "node_b");
  TransportConfig h = loopback(79, "hmi");
  h.security = security_for(dir, "hmi");
  auto cell = make_transport(a);
  auto controller = make_transport(b);
  auto hmi = make_transport(h);
  QosSpec qos;

  // Subscribing is allowed: the HMI sees what the cell publishes.
  Inbox hmi_inbox;
  auto hmi_reader = hmi->create_reader("/vacgrasp/grasps", "vg::GraspCommand", qos, hmi_inbox.handler());
  auto cell_writer = cell->create_writer("/vacgrasp/grasps", "vg::GraspCommand", qos);
  ASSERT_TRUE(wait_for([&] { return cell_writer->matched_readers() > 0; }, std::chrono::seconds(15)))
      << "the read-only HMI's reader was not matched (its subscribe permission failed)";
  cell_writer->write(test_sample());
  EXPECT_TRUE(wait_for([&] { return hmi_inbox.count() > 0; }, std::chrono::seconds(5)));

  // Publishing is not: the cell's reader of commands matches the controller's writer, never the HMI's.
  Inbox cell_inbox;
  auto cell_reader = cell->create_reader("/gripper/command", "vg::GripperCommand", qos, cell_inbox.handler());
  std::unique_ptr<TransportWriter> hmi_writer;
  std::string refused;
  try {
    hmi_writer = hmi->create_writer("/gripper/command", "vg::GripperCommand", qos);
  } catch (const std::exception& e) {
    refused = e.what();
  }
  auto controller_writer = controller->create_writer("/gripper/command", "vg::GripperCommand", qos);
  ASSERT_TRUE(wait_for([&] { return cell_reader->matched_writers() > 0; }, std::chrono::seconds(15)))
      << "the control writer (full identity) did not match: this test would prove nothing";
  if (hmi_writer) {
    // Keep writing for 3 s after the control matched: time enough to match if it could.
    const auto until = Clock::now() + std::chrono::seconds(3);
    while (Clock::now() < until) {
      hmi_writer->write(test_sample());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_EQ(hmi_writer->matched_readers(), 0) << "the read-only HMI's writer was matched";
    EXPECT_EQ(cell_reader->matched_writers(), 1) << "only the controller's writer may match";
    EXPECT_EQ(cell_inbox.count(), 0u) << "a sample of the read-only HMI reached the cell";
  } else {
    EXPECT_NE(refused, "");
  }
}

TEST(FastDdsSecurity, PermissionsSignedByAnotherCaAreRefusedNamingTheFiles) {
  TempDir dir("security_wrong_ca");
  TempDir other("security_other_ca");
  ASSERT_EQ(make_test_pki(dir, {"node_a"}), "");
  ASSERT_EQ(make_test_pki(other, {"node_a"}), "");
  TransportConfig a = loopback(189, "secure-a");
  a.security = security_for(dir, "node_a");
  a.security->permissions = other.file("permissions.p7s");  // signature does not verify with dir's CA
  try {
    make_transport(a);
    FAIL() << "a participant whose permissions are signed by an untrusted CA was created";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("Fast DDS refused the security configuration"), std::string::npos) << message;
    EXPECT_NE(message.find(other.file("permissions.p7s")), std::string::npos) << message;
  }
}

std::string security_block(const std::string& indent) {
  return indent + "security:\n" + indent + "  identity_ca: pki/ca.pem\n" + indent +
         "  identity_certificate: pki/node_a.pem\n" + indent + "  private_key: pki/node_a.key\n" + indent +
         "  permissions_ca: pki/ca.pem\n" + indent + "  governance: pki/governance.p7s\n" + indent +
         "  permissions: pki/permissions.p7s\n";
}

// The graph loader only checks that the files exist: placeholders in dir/pki.
void write_placeholders(const TempDir& dir, const std::vector<std::string>& names) {
  std::filesystem::create_directories(dir.path() / "pki");
  for (const auto& n : names) dir.write("pki/" + n, "placeholder");
}

TEST(GraphSecurity, RelativeSecurityPathsResolveAgainstTheGraphFile) {
  TempDir dir("security_graph_ok");
  write_placeholders(dir, {"ca.pem", "node_a.pem", "node_a.key", "governance.p7s", "permissions.p7s"});
  const std::string graph = dir.write("g.yaml", "dds:\n  domain_id: 190\n" + security_block("  ") + "components:\n  - {id: a, plugin: test_source}\n");
  const Graph g = load_graph_file(graph);
  ASSERT_TRUE(g.transport.security.has_value());
  EXPECT_EQ(g.transport.security->private_key, dir.file("pki/node_a.key"));
  EXPECT_EQ(g.transport.security->governance, dir.file("pki/governance.p7s"));
  EXPECT_EQ(g.transport.security->identity_ca, g.transport.security->permissions_ca);
  EXPECT_FALSE(load_graph_file(dir.write("plain.yaml", "dds: {domain_id: 190}\ncomponents:\n  - {id: a, plugin: test_source}\n"))
                   .transport.security.has_value());
}

TEST(GraphSecurity, MissingSecurityFileIsALocatedError) {
  TempDir dir("security_graph_missing");
  write_placeholders(dir, {"ca.pem", "node_a.pem", "governance.p7s", "permissions.p7s"});  // no node_a.key
  const std::string graph = dir.write("g.yaml", "dds:\n  domain_id: 190\n" + security_block("  ") + "components:\n  - {id: a, plugin: test_source}\n");
  try {
    load_graph_file(graph);
    FAIL() << "a graph naming a missing private key was accepted";
  } catch (const ConfigError& e) {
    // private_key is on line 6 of the file, its value at column 18.
    EXPECT_NE(std::string(e.what()).find(graph + ":6:18: dds.security.private_key: file not found: " +
                                         dir.file("pki/node_a.key")),
              std::string::npos)
        << e.what();
  }
}

TEST(GraphSecurity, MissingAndUnknownSecurityFieldsAreLocatedErrors) {
  const std::string text =
      "dds:\n  security:\n    identity_ca: /etc/hostname\n    identity_certificat: /etc/hostname\n"
      "components:\n  - {id: a, plugin: test_source}\n";
  try {
    load_graph_text(text, "g.yaml");
    FAIL() << "an incomplete security block was accepted";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("g.yaml:4:26: dds.security.identity_certificat: unknown field"), std::string::npos)
        << message;
    EXPECT_NE(message.find("dds.security.private_key: missing"), std::string::npos) << message;
    EXPECT_NE(message.find("dds.security.permissions: missing"), std::string::npos) << message;
  }
}

TEST(GraphSecurity, SecurityWithCycloneDdsIsRefused) {
  TempDir dir("security_graph_cyclone");
  write_placeholders(dir, {"ca.pem", "node_a.pem", "node_a.key", "governance.p7s", "permissions.p7s"});
  const std::string graph = dir.write(
      "g.yaml", "dds:\n  middleware: cyclonedds\n  domain_id: 190\n" + security_block("  ") + "components:\n  - {id: a, plugin: test_source}\n");
  try {
    load_graph_file(graph);
    FAIL() << "security with cyclonedds was accepted by the graph loader";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("dds.security is implemented for middleware fastdds only"),
              std::string::npos)
        << e.what();
  }
  // `--middleware cyclonedds` overrides the graph after loading: the transport refuses too.
  TransportConfig c = loopback(190, "cyclone");
  c.middleware = "cyclonedds";
  c.security = security_for(dir, "node_a");
  try {
    make_transport(c);
    FAIL() << "a Cyclone DDS transport with security was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("dds.security is implemented for middleware fastdds only"),
              std::string::npos)
        << e.what();
  }
}

TEST(FastDdsSecurity, OpensslIsAvailableForTheSecurityTests) {
  // Not skipped when missing: the secure tests above would prove nothing.
  EXPECT_TRUE(openssl_available()) << "the openssl command is missing: apt-get install openssl (deploy/apt-packages.txt)";
}

}  // namespace
