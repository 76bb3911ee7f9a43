// DDS Security material: what `pse security init` writes passes its own
// checks; expired, foreign, tampered and missing files are refused with a
// message naming the file; and Cyclone enforces the per-role grants.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/security/material.h"
#include "tests/util/messages.h"
#include "tests/util/test_util.h"

namespace pse::security {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

// Material whose grants cover the test runs (HermeticBusOptions: run ids test-*).
std::string FreshMaterial(const std::string& name, const std::string& partition = "test-*") {
  const std::string dir = ::testing::TempDir() + "/security-" + name + "-" + std::to_string(::getpid());
  fs::remove_all(dir);
  MaterialOptions options;
  options.out_dir = dir;
  options.validity = ValidForDays(2);
  options.partition = partition;
  WriteSecurityMaterial(options);
  return dir;
}

// The message CheckSecurityFiles throws, or "" if it accepts the files.
std::string Refusal(const SecurityFiles& files) {
  try {
    CheckSecurityFiles(files);
    return "";
  } catch (const Error& e) {
    return e.what();
  }
}

// The text between <tag> and </tag> in a document, "" if absent.
std::string Element(const std::string& text, const std::string& tag) {
  const size_t begin = text.find("<" + tag + ">"), end = text.find("</" + tag + ">");
  if (begin == std::string::npos || end == std::string::npos) return "";
  return text.substr(begin, end - begin);
}

TEST(SecurityTest, MaterialPassesItsOwnChecksForEveryRole) {
  const std::string dir = FreshMaterial("every-role");
  for (const RoleGrant& grant : DefaultRoles()) {
    EXPECT_EQ(Refusal(FilesForRole(dir, grant.role)), "") << grant.role;
  }
  // A role folder stands alone: mounted by itself (compose, a Kubernetes Secret) it is all a service needs.
  const std::string alone = dir + "-actor-alone";
  fs::remove_all(alone);
  fs::create_directories(alone);
  fs::copy(dir + "/actor", alone + "/actor", fs::copy_options::recursive);
  EXPECT_EQ(FilesForRole(alone, "actor").identity_ca, alone + "/actor/ca.pem");
  EXPECT_EQ(Refusal(FilesForRole(alone, "actor")), "");
  EXPECT_FALSE(fs::exists(alone + "/actor/ca.key")) << "the CA's key stays out of every role folder";
  EXPECT_EQ(fs::status(dir + "/ca.key").permissions() & fs::perms::group_read, fs::perms::none);
  EXPECT_EQ(fs::status(dir + "/actor/identity.key").permissions() & fs::perms::others_read, fs::perms::none);
}

TEST(SecurityTest, RolesAreLeastPrivilege) {
  const std::string dir = FreshMaterial("grants");
  const std::string actor = ReadWholeFile(dir + "/actor/permissions.p7s").value();
  EXPECT_NE(actor.find("<subject_name>CN=pse-actor,O=pse</subject_name>"), std::string::npos);
  EXPECT_EQ(Element(actor, "publish").find("pse_weights"), std::string::npos) << "actors never publish weights";
  EXPECT_NE(Element(actor, "publish").find("pse_trajectories"), std::string::npos);
  EXPECT_NE(Element(actor, "subscribe").find("pse_weights"), std::string::npos);
  const std::string robot = ReadWholeFile(dir + "/robot/permissions.p7s").value();
  EXPECT_EQ(Element(robot, "publish"), "") << "robots publish nothing";
  EXPECT_EQ(Element(robot, "subscribe").find("pse_trajectories"), std::string::npos);
  const std::string learner = ReadWholeFile(dir + "/learner/permissions.p7s").value();
  EXPECT_NE(Element(learner, "publish").find("pse_weights"), std::string::npos);
  EXPECT_EQ(Element(learner, "subscribe").find("pse_trajectories"), std::string::npos);
}

TEST(SecurityTest, ExpiredCertificateIsRefusedNamingTheFile) {
  const std::string dir = FreshMaterial("expired");
  const Pem ca{ReadWholeFile(dir + "/ca.pem").value(), ReadWholeFile(dir + "/ca.key").value()};
  const auto now = std::chrono::system_clock::now();
  const Pem old = IssueCertificate(ca, SubjectForRole("actor"), {now - std::chrono::hours(48), now - std::chrono::hours(1)});
  const SecurityFiles files = FilesForRole(dir, "actor");
  WriteFileAtomically(files.identity_certificate, old.certificate);
  WriteFileAtomically(files.private_key, old.private_key);
  const std::string refusal = Refusal(files);
  EXPECT_NE(refusal.find(files.identity_certificate), std::string::npos) << refusal;
  EXPECT_NE(refusal.find("expired"), std::string::npos) << refusal;
}

TEST(SecurityTest, CertificateOfAnotherCaIsRefused) {
  const std::string mine = FreshMaterial("ca-mine"), theirs = FreshMaterial("ca-theirs");
  SecurityFiles files = FilesForRole(mine, "learner");
  files.identity_certificate = FilesForRole(theirs, "learner").identity_certificate;
  files.private_key = FilesForRole(theirs, "learner").private_key;
  const std::string refusal = Refusal(files);
  EXPECT_NE(refusal.find(files.identity_certificate), std::string::npos) << refusal;
  EXPECT_NE(refusal.find("does not chain to the CA"), std::string::npos) << refusal;
  // And a permissions document signed by the other CA.
  files = FilesForRole(mine, "learner");
  files.permissions = FilesForRole(theirs, "learner").permissions;
  EXPECT_NE(Refusal(files).find("signature does not verify"), std::string::npos) << Refusal(files);
}

TEST(SecurityTest, PermissionsWithABadSignatureAreRefused) {
  const std::string dir = FreshMaterial("tampered");
  const SecurityFiles files = FilesForRole(dir, "actor");
  std::string text = ReadWholeFile(files.permissions).value();
  // The escalation an actor would want: publishing weights.
  const std::string allowed = "<topic>pse_trajectories</topic>";
  ASSERT_NE(text.find(allowed), std::string::npos) << text;
  text.replace(text.find(allowed), allowed.size(), "<topic>pse_weights</topic>");
  WriteFileAtomically(files.permissions, text);
  const std::string refusal = Refusal(files);
  EXPECT_NE(refusal.find("permissions document " + files.permissions), std::string::npos) << refusal;
  EXPECT_NE(refusal.find("signature does not verify"), std::string::npos) << refusal;
}

TEST(SecurityTest, MissingOrMismatchedFilesAreNamed) {
  const std::string dir = FreshMaterial("missing");
  SecurityFiles files = FilesForRole(dir, "replay");
  files.private_key = FilesForRole(dir, "actor").private_key;
  EXPECT_NE(Refusal(files).find("the key does not belong to the certificate"), std::string::npos) << Refusal(files);
  fs::remove(dir + "/governance.p7s");
  fs::remove(dir + "/replay/governance.p7s");  // And the role folder's copy.
  files = FilesForRole(dir, "replay");
  EXPECT_NE(Refusal(files).find("cannot read the governance document " + files.governance), std::string::npos)
      << Refusal(files);
  // The participant refuses to start on them, with the same message.
  bus::BusOptions options = testing::HermeticBusOptions("missing-files");
  options.security = files;
  try {
    bus::Participant participant(options);
    ADD_FAILURE() << "a participant started without its governance document";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(files.governance), std::string::npos) << e.what();
  }
}

bus::BusOptions SecureOptions(const std::string& dir, const std::string& role) {
  bus::BusOptions options = testing::HermeticBusOptions("secure-bus");
  options.security = FilesForRole(dir, role);
  return options;
}

std::string CreationRefusal(const std::function<void()>& create) {
  try {
    create();
    return "";
  } catch (const Error& e) {
    return e.what();
  }
}

// The grants name the run's partition, not every partition; material without
// a run is refused.
TEST(SecurityTest, PermissionsNameTheRunsPartition) {
  const std::string dir = FreshMaterial("partition", "navigation");
  const std::string grant = ReadWholeFile(dir + "/learner/permissions.p7s").value_or("");
  EXPECT_NE(grant.find("<partition>navigation</partition>"), std::string::npos) << grant;
  EXPECT_EQ(grant.find("<partition>*</partition>"), std::string::npos) << grant;
  MaterialOptions none;
  none.out_dir = dir + "-none";
  none.validity = ValidForDays(1);
  const std::string refused = CreationRefusal([&] { WriteSecurityMaterial(none); });
  EXPECT_NE(refused.find("run id"), std::string::npos) << "material without a run id: " << refused;
}

// Rotation keeps the CA and issues every role a new identity, keeping the old
// certificate; the old identity stays valid until the replaced ones are
// revoked, then it is refused by name, and the new one is not.
TEST(SecurityTest, RotationReplacesIdentitiesAndRevocationRefusesTheReplacedOnes) {
  const std::string dir = FreshMaterial("rotate");
  const std::string stolen = dir + "-stolen";
  fs::remove_all(stolen);
  fs::copy(dir, stolen, fs::copy_options::recursive);
  const std::string ca_before = ReadWholeFile(dir + "/ca.pem").value_or("");
  const std::string old_cert = ReadWholeFile(dir + "/actor/identity.pem").value_or("");
  MaterialOptions rotate;
  rotate.out_dir = dir;
  rotate.validity = ValidForDays(2);
  rotate.partition = "test-*";
  rotate.rotate = true;
  WriteSecurityMaterial(rotate);
  EXPECT_EQ(ReadWholeFile(dir + "/ca.pem").value_or(""), ca_before) << "the CA is kept";
  const std::string new_cert = ReadWholeFile(dir + "/actor/identity.pem").value_or("");
  EXPECT_NE(new_cert, old_cert);
  EXPECT_EQ(ReadWholeFile(dir + "/actor/replaced/" + SerialOf(old_cert) + ".pem").value_or(""), old_cert);
  // The old identity (a copy of the files as they were) with the rotated CA: still good.
  SecurityFiles old_files = FilesForRole(stolen, "actor");
  EXPECT_EQ(Refusal(old_files), "");
  for (const RoleGrant& grant : DefaultRoles()) EXPECT_EQ(Refusal(FilesForRole(dir, grant.role)), "") << grant.role;

  EXPECT_EQ(WriteRevocationList(dir, ValidForDays(2)), static_cast<int>(DefaultRoles().size()));
  for (const RoleGrant& grant : DefaultRoles()) {
    const SecurityFiles files = FilesForRole(dir, grant.role);
    EXPECT_EQ(files.revocation_list, dir + "/" + grant.role + "/crl.pem") << "each role folder's copy";
    EXPECT_EQ(Refusal(files), "") << grant.role << ": the new identity is not revoked";
  }
  old_files.revocation_list = dir + "/crl.pem";
  const std::string refusal = Refusal(old_files);
  EXPECT_NE(refusal.find("revoked (serial " + SerialOf(old_cert) + ")"), std::string::npos) << refusal;
  EXPECT_NE(refusal.find(old_files.identity_certificate), std::string::npos) << refusal;
  // A revocation list of another CA is refused, not trusted.
  const std::string other = FreshMaterial("rotate-other");
  WriteRevocationList(other, ValidForDays(1));
  SecurityFiles foreign_list = FilesForRole(dir, "actor");
  foreign_list.revocation_list = other + "/crl.pem";
  EXPECT_NE(Refusal(foreign_list).find("not signed by the identity CA"), std::string::npos) << Refusal(foreign_list);
  // Rotating needs the CA: a new one would cut off every running service.
  MaterialOptions nothing = rotate;
  nothing.out_dir = dir + "-empty";
  const std::string no_ca = CreationRefusal([&] { WriteSecurityMaterial(nothing); });
  EXPECT_NE(no_ca.find("needs the run's CA"), std::string::npos) << "rotated without a CA: " << no_ca;
}

// Cyclone's access control enforces each role's grant when an endpoint is
// created: an actor cannot make a weights writer, a robot no trajectory writer.
// (One identity per process and domain, so each role runs in its own domain here.)
TEST(SecurityTest, RolesCannotCreateWritersTheirGrantDenies) {
  const std::string dir = FreshMaterial("grants-enforced");
  bus::BusOptions actor_options = SecureOptions(dir, "actor");
  bus::Participant actor(actor_options);
  const std::string refused = CreationRefusal([&] { bus::Publisher<proto::WeightsSnapshot> w(actor, bus::topics::kWeights); });
  EXPECT_NE(refused.find("pse_weights"), std::string::npos) << refused;
  EXPECT_EQ(CreationRefusal([&] { bus::Publisher<proto::TrajectoryChunk> w(actor, bus::topics::kTrajectories); }), "");

  bus::BusOptions robot_options = SecureOptions(dir, "robot");
  robot_options.domain_id = actor_options.domain_id == 230 ? 229 : actor_options.domain_id + 1;
  bus::Participant robot(robot_options);
  EXPECT_NE(CreationRefusal([&] { bus::Publisher<proto::TrajectoryChunk> w(robot, bus::topics::kTrajectories); }), "");
  EXPECT_EQ(CreationRefusal([&] { bus::Subscriber<proto::WeightsSnapshot> r(robot, bus::topics::kWeights); }), "");

  // A learner of another run: its grant names that run's partition, so
  // Cyclone refuses its weights writer in this one.
  const std::string elsewhere = FreshMaterial("grants-other-run", "another-run");
  bus::BusOptions stranger_options = SecureOptions(elsewhere, "learner");
  stranger_options.domain_id = robot_options.domain_id == 230 ? 228 : robot_options.domain_id + 1;
  bus::Participant stranger(stranger_options);
  EXPECT_NE(CreationRefusal([&] { bus::Publisher<proto::WeightsSnapshot> w(stranger, bus::topics::kWeights); }), "");

  // A second identity in a domain this process already joined is refused.
  const std::string second = CreationRefusal([&] { bus::Participant other(SecureOptions(dir, "learner")); });
  EXPECT_NE(second.find("one identity per process"), std::string::npos) << second;
}

}  // namespace
}  // namespace pse::security
