// DDS Security: the keystore launch_scripts/security.sh makes, loaded through
// the `secure` participant profile. Authorised components exchange data; a participant without a
// certificate, with a certificate of another CA, or with permissions for other topics neither
// reads nor writes a pipeline topic; tampered permissions are refused at creation.
//
// The keystores come from the ctest fixture Security.Keystores, in the build tree
// (AFFORD_TEST_KEYSTORE: the pipeline's keystore plus the enclave /intruder/other_topics;
// AFFORD_TEST_FOREIGN_KEYSTORE: a keystore of another CA holding its own /afford/perception).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "afford/common/error.hpp"
#include "afford/dds/node.hpp"
#include "afford_msgs/msg/ComponentStatusPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "afford_msgs/msg/TaskRequestPubSubTypes.h"
#include "dds_test_support.hpp"
#include "rtps_spoof.hpp"

using namespace afford::dds;
using namespace std::chrono_literals;
using afford::test::eventually;
namespace fs = std::filesystem;

namespace {

using Primitives = afford_msgs::msg::PrimitiveArrayPubSubType;

#define REQUIRE_KEYSTORES()                                                                             \
  const std::string keystore = AFFORD_TEST_KEYSTORE;                                                    \
  const std::string foreign_keystore = AFFORD_TEST_FOREIGN_KEYSTORE;                                    \
  if (!fs::exists(keystore + "/public/identity_ca.cert.pem") ||                                         \
      !fs::exists(foreign_keystore + "/public/identity_ca.cert.pem")) {                                 \
    GTEST_SKIP() << "no keystores at " << keystore << " and " << foreign_keystore                       \
                 << ": run through ctest (fixture Security.Keystores runs launch_scripts/security.sh)"; \
  }

// Each test on a domain of its own: a secure participant's discovery is the shm_udp profile's
// multicast, so tests running in parallel must not meet.
ParticipantOptions secure(int domain, const std::string& keystore, const std::string& enclave) {
  ParticipantOptions o = afford::test::loopback_participant(domain);
  o.transport = "secure";
  o.keystore = keystore;
  o.enclave = enclave;
  return o;
}

afford_msgs::msg::PrimitiveArray primitives_message(const std::string& tag) {
  afford_msgs::msg::PrimitiveArray m;
  m.header().frame_id(tag);
  return m;
}

// Counts what a reader receives, and which tags.
struct Counter {
  std::atomic<int> count{0};
  std::atomic<int> intruder{0};
  auto callback() {
    return [this](afford_msgs::msg::PrimitiveArray& m, const auto&) {
      count++;
      if (m.header().frame_id() == "intruder") intruder++;
    };
  }
};

// The authorised pair: perception publishes /afford/primitives, the hierarchy reads it. The
// control of every refusal test: while the intruder gets nothing, the authorised reader does.
struct AuthorisedPair {
  Participant perception, hierarchy;
  Writer<Primitives> writer;
  Counter received;
  Reader<Primitives> reader;
  AuthorisedPair(int domain, const std::string& keystore)
      : perception(secure(domain, keystore, "/afford/perception")),
        hierarchy(secure(domain, keystore, "/afford/affordance_hierarchy")),
        writer(perception, "/afford/primitives", "sensor_stream"),
        reader(hierarchy, "/afford/primitives", "sensor_stream", received.callback()) {}
  // Publishes every 50 ms until the authorised reader has `wanted` samples or `deadline` passed;
  // returns how many it got. The wait is for the secure handshake and key exchange, which take
  // well under a second on a quiet machine and several times that under load.
  int publish_until(int wanted, std::chrono::milliseconds deadline) {
    const auto end = std::chrono::steady_clock::now() + deadline;
    auto m = primitives_message("world");
    while (received.count.load() < wanted && std::chrono::steady_clock::now() < end) {
      writer.write(m);
      std::this_thread::sleep_for(50ms);
    }
    return received.count.load();
  }
};

// The intruder's side on one pipeline topic: what it reads, and whether what it writes arrives.
// A writer or reader the intruder cannot even create counts as refused.
template <class MakeParticipant>
void expect_intruder_locked_out(int domain, const std::string& keystore, MakeParticipant make_intruder) {
  AuthorisedPair pair(domain, keystore);
  std::unique_ptr<Participant> intruder = make_intruder();
  Counter stolen;
  std::unique_ptr<Reader<Primitives>> spy;
  std::unique_ptr<Writer<Primitives>> forger;
  try {
    spy = std::make_unique<Reader<Primitives>>(*intruder, "/afford/primitives", "sensor_stream",
                                               stolen.callback());
  } catch (const std::runtime_error&) {
    // Access control refused the reader locally: nothing can be read.
  }
  try {
    forger = std::make_unique<Writer<Primitives>>(*intruder, "/afford/primitives", "sensor_stream");
  } catch (const std::runtime_error&) {
  }
  // The intruder forges and spies for as long as the authorised pair needs to exchange 20 samples
  // (the control: the handshakes were done and data flowed while the intruder tried), at most
  // 120 s, the deadline for a loaded machine's secure handshakes.
  std::atomic<bool> done{false};
  std::thread forging([&] {
    auto m = primitives_message("intruder");
    while (forger && !done.load()) {
      forger->write(m);
      std::this_thread::sleep_for(50ms);
    }
  });
  const auto started = std::chrono::steady_clock::now();
  const int authorised = pair.publish_until(20, 120s);
  const double handshake_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  // Then on for at least 4 s in all (the intruder's own handshakes run beside the pair's and
  // take as long) and 10 samples more, so what the intruder sent after them had time to arrive.
  const auto at_least = started + 4s;
  while (std::chrono::steady_clock::now() < at_least) pair.publish_until(pair.received.count.load() + 1, 1s);
  pair.publish_until(pair.received.count.load() + 10, 10s);
  done = true;
  forging.join();
  EXPECT_GE(authorised, 20) << "control: the authorised reader received only " << authorised
                            << " samples in 120 s of publishing (waited for the secure handshake between "
                               "/afford/perception and /afford/affordance_hierarchy): the test means nothing";
  std::cout << "[security] the authorised pair had exchanged 20 samples " << handshake_s
            << " s after the intruder joined" << std::endl;
  // The intruder's reader may well see the intruder's own writer: only the pipeline's samples count.
  EXPECT_EQ(stolen.count.load() - stolen.intruder.load(), 0) << "the intruder read a pipeline topic";
  EXPECT_EQ(pair.received.intruder.load(), 0) << "the intruder's samples reached a component";
  if (spy) {
    EXPECT_EQ(spy->matched_writers(), forger ? 1u : 0u) << "the intruder's reader matched a pipeline writer";
  }
  if (forger) {
    EXPECT_EQ(forger->matched_readers(), spy ? 1u : 0u) << "the intruder's writer matched a pipeline reader";
  }
}

}  // namespace

TEST(Security, AuthorisedComponentsExchangeDataAndStatus) {
  REQUIRE_KEYSTORES();
  AuthorisedPair pair(171, keystore);
  EXPECT_TRUE(eventually([&] { return pair.writer.matched_readers() == 1; }, 120s))
      << "the secured writer matched no reader in 120 s (waited for authentication and discovery)";
  EXPECT_GE(pair.publish_until(5, 120s), 5) << "the authorised reader got fewer than 5 samples in 120 s";
  // The participant really is secured: the plugins and the enclave's files are in its QoS.
  const auto& properties = pair.perception.get().get_qos().properties().properties();
  auto value = [&](const std::string& name) {
    for (const auto& p : properties) {
      if (p.name() == name) return p.value();
    }
    return std::string();
  };
  EXPECT_EQ(value("dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(value("dds.sec.auth.builtin.PKI-DH.identity_certificate"),
            "file://" + keystore + "/enclaves/afford/perception/cert.pem");
  // UDP only: Fast DDS 2.9 makes shared-memory segments world-readable, and a secured run's would
  // hold its handshake messages.
  const auto& transport = pair.perception.get().get_qos().transport();
  EXPECT_FALSE(transport.use_builtin_transports) << "the builtin transports include shared memory";
  ASSERT_FALSE(transport.user_transports.empty());
  for (const auto& t : transport.user_transports) {
    EXPECT_EQ(std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t), nullptr)
        << "a secured participant has a shared-memory transport";
  }
}

TEST(Security, NodesTakeTheEnclaveOfTheirComponent) {
  REQUIRE_KEYSTORES();
  NodeOptions options;
  options.participant = secure(172, keystore, "");
  options.status_period = 0.2;
  // A node named "monitor" gets /afford/monitor, whose permissions let it read the status that
  // the node "perception" (enclave /afford/perception) publishes.
  Node perception("perception", options);
  Node monitor("monitor", options);
  std::atomic<int> statuses{0};
  Reader<afford_msgs::msg::ComponentStatusPubSubType> reader(
      monitor.participant(), "/afford/status", "status",
      [&](afford_msgs::msg::ComponentStatus& s, const auto&) {
        if (s.component_name() == "perception") statuses++;
      });
  EXPECT_TRUE(eventually([&] { return statuses.load() >= 2; }, 120s))
      << "the monitor received " << statuses.load()
      << " of 2 perception statuses in 120 s (waited for the secure handshake)";
  // ... and the permissions deny what the component does not do: perception does not read tasks.
  EXPECT_THROW(Reader<afford_msgs::msg::TaskRequestPubSubType>(perception.participant(), "/afford/task",
                                                               "command", [](auto&, const auto&) {}),
               std::runtime_error);
}

TEST(Security, ParticipantWithoutCertificateNeitherReadsNorWrites) {
  REQUIRE_KEYSTORES();
  expect_intruder_locked_out(173, keystore, [] {
    ParticipantOptions o = afford::test::loopback_participant(173);
    o.transport = "shm_udp";  // the same transports as `secure`, no security
    return std::make_unique<Participant>(o);
  });
}

TEST(Security, CertificateFromAnotherCaIsNotAuthenticated) {
  REQUIRE_KEYSTORES();
  // The foreign keystore's /afford/perception: the right name, signed by the wrong CA.
  expect_intruder_locked_out(174, keystore, [&] {
    return std::make_unique<Participant>(secure(174, foreign_keystore, "/afford/perception"));
  });
}

TEST(Security, PermissionsForOtherTopicsGrantNoPipelineTopic) {
  REQUIRE_KEYSTORES();
  // Signed by our CA, but granted only /other/topic.
  expect_intruder_locked_out(175, keystore, [&] {
    return std::make_unique<Participant>(secure(175, keystore, "/intruder/other_topics"));
  });
  // Its identity itself is valid: it may use the topic it was granted.
  Participant p(secure(176, keystore, "/intruder/other_topics"));
  EXPECT_NO_THROW(Writer<afford_msgs::msg::TaskRequestPubSubType>(p, "/other/topic", "state"));
}

TEST(Security, TamperedPermissionsAreRefused) {
  REQUIRE_KEYSTORES();
  // A copy of perception's enclave whose signed permissions were edited to grant /afford/task.
  const fs::path copy = fs::temp_directory_path() / ("afford_tampered_" + std::to_string(::getpid()));
  const fs::path enclave = copy / "enclaves/afford/perception";
  fs::create_directories(enclave);
  fs::copy(fs::path(keystore) / "enclaves/afford/perception", enclave,
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const fs::path p7s = enclave / "permissions.p7s";
  std::stringstream text;
  text << std::ifstream(p7s).rdbuf();
  std::string s = text.str();
  const auto at = s.find("rt/afford/primitives");
  ASSERT_NE(at, std::string::npos);
  s.replace(at, std::string("rt/afford/primitives").size(), "rt/afford/task");
  std::ofstream(p7s, std::ios::trunc) << s;
  EXPECT_THROW(Participant(secure(177, copy.string(), "/afford/perception")), std::runtime_error);
  // The untouched enclave still works, so it is the tampering that was refused.
  EXPECT_NO_THROW(Participant(secure(177, keystore, "/afford/perception")));
  fs::remove_all(copy);
}

namespace {

// A copy of `enclave` of `keystore` in a fresh temporary keystore, removed with the object.
struct EnclaveCopy {
  fs::path root, dir;
  EnclaveCopy(const std::string& keystore, const std::string& enclave, const std::string& tag)
      : root(fs::temp_directory_path() / ("afford_" + tag + "_" + std::to_string(::getpid()))),
        dir(root / ("enclaves" + enclave)) {
    fs::remove_all(root);
    fs::create_directories(dir);
    fs::copy(fs::path(keystore) / ("enclaves" + enclave), dir,
             fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  }
  ~EnclaveCopy() { fs::remove_all(root); }
};

std::string read_text(const fs::path& p) {
  std::stringstream s;
  s << std::ifstream(p).rdbuf();
  return s.str();
}

// `text` with the first `from` replaced by `to`, or a test failure.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the document";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// S/MIME-signs `xml` into `out` as security.sh does, with the given signer; true on success.
bool smime_sign(const fs::path& dir, const std::string& xml, const fs::path& out, const fs::path& cert,
                const fs::path& key) {
  const fs::path in = dir / "forged.xml";
  std::ofstream(in, std::ios::trunc) << xml;
  const std::string command = "openssl smime -sign -text -in '" + in.string() + "' -out '" + out.string() +
                              "' -signer '" + cert.string() + "' -inkey '" + key.string() + "' 2>/dev/null";
  return std::system(command.c_str()) == 0;
}

}  // namespace

// The attack of CVE-2023-24010 on Debian's Fast DDS 2.9.1: a component re-signs permissions that
// grant it every topic with its own identity key. The keystore's permissions CA signs no identity,
// so no component key chains to it and the document is refused. The control: the same document
// signed by the permissions CA is accepted and grants /afford/task, which the monitor's real
// permissions do not: the refusal is the signer's, and the document would have been a real grant.
TEST(Security, PermissionsReSignedWithAnIdentityKeyAreRefused) {
  REQUIRE_KEYSTORES();
  EnclaveCopy copy(keystore, "/afford/monitor", "resigned_permissions");
  const std::string all_topics = replaced(read_text(copy.dir / "permissions.xml"),
                                          "<topic>rt/afford/status</topic>", "<topic>*</topic>");
  ASSERT_TRUE(smime_sign(copy.dir, all_topics, copy.dir / "permissions.p7s", copy.dir / "cert.pem",
                         copy.dir / "key.pem"));
  EXPECT_THROW(Participant(secure(179, copy.root.string(), "/afford/monitor")), std::runtime_error)
      << "permissions signed with the monitor's own identity key were accepted";

  ASSERT_TRUE(smime_sign(copy.dir, all_topics, copy.dir / "permissions.p7s",
                         fs::path(keystore) / "public/permissions_ca.cert.pem",
                         fs::path(keystore) / "private/permissions_ca.key.pem"));
  Participant granted(secure(179, copy.root.string(), "/afford/monitor"));
  EXPECT_NO_THROW(Writer<afford_msgs::msg::TaskRequestPubSubType>(granted, "/afford/task", "command"));
  Participant real(secure(179, keystore, "/afford/monitor"));
  EXPECT_THROW(Writer<afford_msgs::msg::TaskRequestPubSubType>(real, "/afford/task", "command"),
               std::runtime_error)
      << "the monitor's own permissions grant /afford/task: the control proves nothing";
}

// The same attack on the governance: a domain opened to unauthenticated participants with join
// access control off, signed with a component's identity key, is refused; signed by the
// permissions CA it is accepted (the document itself is valid).
TEST(Security, GovernanceReSignedWithAnIdentityKeyIsRefused) {
  REQUIRE_KEYSTORES();
  EnclaveCopy copy(keystore, "/afford/monitor", "resigned_governance");
  std::string open = read_text(fs::path(keystore) / "enclaves/governance.xml");
  open =
      replaced(open, "<allow_unauthenticated_participants>false", "<allow_unauthenticated_participants>true");
  open = replaced(open, "<enable_join_access_control>true", "<enable_join_access_control>false");
  ASSERT_TRUE(
      smime_sign(copy.dir, open, copy.dir / "governance.p7s", copy.dir / "cert.pem", copy.dir / "key.pem"));
  EXPECT_THROW(Participant(secure(180, copy.root.string(), "/afford/monitor")), std::runtime_error)
      << "a governance signed with the monitor's own identity key was accepted";
  ASSERT_TRUE(smime_sign(copy.dir, open, copy.dir / "governance.p7s",
                         fs::path(keystore) / "public/permissions_ca.cert.pem",
                         fs::path(keystore) / "private/permissions_ca.key.pem"));
  EXPECT_NO_THROW(Participant(secure(180, copy.root.string(), "/afford/monitor")));
}

// security.sh deploy: the enclaves without the CA keys, usable as a keystore.
TEST(Security, DeployedKeystoreHoldsNoCaKeyAndWorks) {
  REQUIRE_KEYSTORES();
  const fs::path out = fs::temp_directory_path() / ("afford_deployed_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string command = "'" + std::string(AFFORD_SECURITY_SH) + "' deploy '" + keystore + "' '" +
                              out.string() + "' /afford/perception /afford/affordance_hierarchy >/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  std::vector<std::string> keys;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (entry.path().filename().string().find("key") != std::string::npos)
      keys.push_back(entry.path().string());
  }
  EXPECT_EQ(keys.size(), 2u)
      << "a deployed keystore holds each enclave's key.pem and nothing else that signs";
  for (const auto& k : keys) EXPECT_EQ(fs::path(k).filename(), "key.pem") << k;
  EXPECT_FALSE(fs::exists(out / "private"));
  EXPECT_FALSE(fs::exists(out / "enclaves/afford/monitor")) << "only the named enclaves are deployed";
  // The deployed pair authenticates and exchanges data (the handshake's deadline: a loaded machine).
  AuthorisedPair pair(185, out.string());
  EXPECT_GE(pair.publish_until(5, 120s), 5) << "the deployed enclaves did not exchange 5 samples in 120 s";
  fs::remove_all(out);
}

TEST(Security, MissingKeystoreOrEnclaveIsNamed) {
  REQUIRE_KEYSTORES();
  ::unsetenv("ROS_SECURITY_KEYSTORE");
  EXPECT_NE(afford::test::invalid_input_message([] {
              Participant p(secure(178, "", "/afford/perception"));
            }).find("needs a keystore"),
            std::string::npos);
  const std::string message =
      afford::test::invalid_input_message([&] { Participant p(secure(178, keystore, "/afford/nobody")); });
  EXPECT_NE(message.find(keystore + "/enclaves/afford/nobody/identity_ca.cert.pem"), std::string::npos)
      << message;
  EXPECT_NE(afford::test::invalid_input_message([&] {
              Participant p(secure(178, keystore, "afford/x"));
            }).find("not an absolute enclave name"),
            std::string::npos);
}

// Spoofed participant removal (CVE-2023-50257's pattern; Debian 12's Fast DDS 2.9.1 obeys it):
// unsigned SPDP DATA claiming to come from /afford/perception and saying it is disposed, sent to
// every metatraffic port of the domain on this host. Two readers of perception's primitives: one
// participant without the removal guard (the control: it drops perception, so the spoof is real
// on this build) and one with it (the deployment's default: it keeps perception authenticated,
// counts the dropped removals, and perception's samples written after the spoof still arrive).
TEST(Security, SpoofedParticipantRemovalIsDropped) {
  REQUIRE_KEYSTORES();
  constexpr int kDomain = 186;
  Participant perception(secure(kDomain, keystore, "/afford/perception"));
  ParticipantOptions unguarded_options = secure(kDomain, keystore, "/afford/affordance_hierarchy");
  unguarded_options.guard_removals = false;
  Participant guarded(secure(kDomain, keystore, "/afford/affordance_hierarchy")),
      unguarded(unguarded_options);
  Writer<Primitives> writer(perception, "/afford/primitives", "sensor_stream");
  Counter got_guarded, got_unguarded;
  Reader<Primitives> guarded_reader(guarded, "/afford/primitives", "sensor_stream", got_guarded.callback());
  Reader<Primitives> unguarded_reader(unguarded, "/afford/primitives", "sensor_stream",
                                      got_unguarded.callback());
  auto m = primitives_message("world");
  // Publishes until `done`, at most `deadline`.
  const auto publish_until = [&](const std::function<bool()>& done, std::chrono::seconds deadline) {
    const auto end = std::chrono::steady_clock::now() + deadline;
    while (!done() && std::chrono::steady_clock::now() < end) {
      writer.write(m);
      std::this_thread::sleep_for(50ms);
    }
    return done();
  };
  ASSERT_TRUE(publish_until(
      [&] {
        return guarded.authenticated(perception) && unguarded.authenticated(perception) &&
               got_guarded.count.load() > 0 && got_unguarded.count.load() > 0;
      },
      120s))
      << "waited 120 s for both readers' handshakes with perception and a first sample each";

  std::array<std::uint8_t, 12> prefix{};
  std::memcpy(prefix.data(), perception.get().guid().guidPrefix.value, 12);
  std::uint32_t sequence = 1;
  const bool dropped_by_control = eventually(
      [&] {
        afford::test::send_to_domain(afford::test::spdp_removal(prefix, sequence++), kDomain);
        return !unguarded.authenticated(perception);
      },
      60s);
  ASSERT_TRUE(dropped_by_control)
      << "waited 60 s for the participant without the guard to drop perception on the spoofed removal: the "
         "spoof did not reach it, and the guard's test proves nothing";
  std::cout << "[security] the spoof removed perception from the unguarded participant after " << sequence - 1
            << " burst(s); the guarded one dropped " << guarded.peers().removals_dropped << " removal(s)"
            << std::endl;
  EXPECT_GT(guarded.peers().removals_dropped, 0u) << "the guarded participant saw none of the removals";
  EXPECT_EQ(guarded.peers().removed, 0) << "the guarded participant removed a peer";
  EXPECT_TRUE(guarded.authenticated(perception)) << "the guarded participant dropped perception";
  const int before = got_guarded.count.load();
  EXPECT_TRUE(publish_until([&] { return got_guarded.count.load() >= before + 10; }, 60s))
      << "waited 60 s for 10 of perception's samples written after the spoof at the guarded reader; got "
      << got_guarded.count.load() - before;
}
