#include "core/security/material.h"

#include <sys/stat.h>

#include <filesystem>

#include "core/error.h"
#include "core/file_io.h"
#include "core/security/documents.h"

namespace pse::security {
namespace {

namespace fs = std::filesystem;

void WritePrivate(const std::string& path, const std::string& bytes, bool secret) {
  WriteFileAtomically(path, bytes);
  if (secret && ::chmod(path.c_str(), 0600) != 0) throw Error("security: cannot chmod 0600 " + path);
}

std::string ReadOrThrow(const std::string& path, const char* what) {
  if (path.empty()) throw Error(std::string("security: no ") + what + " file given");
  std::optional<std::string> bytes = ReadWholeFile(path);
  if (!bytes) throw Error(std::string("security: cannot read the ") + what + " " + path);
  return *bytes;
}

void Require(const std::string& problem, const std::string& path, const char* what) {
  if (!problem.empty()) throw Error(std::string("security: ") + what + " " + path + ": " + problem);
}

}  // namespace

SecurityFiles FilesForRole(const std::string& dir, const std::string& role) {
  const fs::path root(dir), mine = fs::path(dir) / role;
  // The shared files: the role's own copy if it has one (a mounted role folder
  // or Secret is then all a service needs), else the folder's.
  const auto shared = [&](const char* name) { return (fs::exists(mine / name) ? mine : root) / name; };
  const fs::path crl = shared("crl.pem");
  return SecurityFiles{shared("ca.pem").string(),         shared("ca.pem").string(),
                       shared("governance.p7s").string(), (mine / "identity.pem").string(),
                       (mine / "identity.key").string(),  (mine / "permissions.p7s").string(),
                       !dir.empty() && fs::exists(crl) ? crl.string() : ""};
}

Validity ValidForDays(int days) {
  const auto now = std::chrono::system_clock::now();
  return Validity{now - std::chrono::hours(1), now + std::chrono::hours(24) * days};
}

std::vector<std::string> WriteSecurityMaterial(const MaterialOptions& options) {
  if (options.partition.empty() ||
      options.partition.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-*?") !=
          std::string::npos) {
    throw Error("security: the grants need the run id they are for (letters, digits, _ . - or the patterns * ?), not '" +
                options.partition + "'");
  }
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) throw Error("security: cannot create " + options.out_dir + ": " + ec.message());
  std::vector<std::string> written;
  const std::string ca_cert_path = (fs::path(options.out_dir) / "ca.pem").string();
  const std::string ca_key_path = (fs::path(options.out_dir) / "ca.key").string();
  Pem ca;
  if (fs::exists(ca_cert_path) && fs::exists(ca_key_path)) {
    ca = Pem{ReadOrThrow(ca_cert_path, "CA certificate"), ReadOrThrow(ca_key_path, "CA key")};
  } else if (options.rotate) {
    throw Error("security: rotating needs the run's CA in " + options.out_dir +
                " (ca.pem and ca.key): a new CA would cut off every running service");
  } else {
    ca = MakeCertificateAuthority(options.ca_subject, options.validity);
    WritePrivate(ca_key_path, ca.private_key, true);
    WritePrivate(ca_cert_path, ca.certificate, false);
    written.insert(written.end(), {ca_cert_path, ca_key_path});
  }
  const std::string governance = (fs::path(options.out_dir) / "governance.p7s").string();
  WritePrivate(governance, SmimeSign(ca, GovernanceXml()), false);
  written.push_back(governance);

  std::vector<std::string> roles = options.roles;
  if (roles.empty()) {  // Every role; when rotating, every role present.
    for (const RoleGrant& grant : options.grants) {
      const bool present = fs::exists(FilesForRole(options.out_dir, grant.role).identity_certificate);
      if (!options.rotate || present) roles.push_back(grant.role);
    }
  }
  if (roles.empty()) throw Error("security: no role to rotate in " + options.out_dir);
  for (const std::string& role : roles) {
    const RoleGrant& grant = FindRole(options.grants, role);
    const SecurityFiles files = FilesForRole(options.out_dir, role);
    fs::create_directories(fs::path(files.identity_certificate).parent_path(), ec);
    if (ec) throw Error("security: cannot create the folder of role " + role + ": " + ec.message());
    if (const std::optional<std::string> old = ReadWholeFile(files.identity_certificate)) {
      const fs::path replaced = fs::path(files.identity_certificate).parent_path() / "replaced";
      fs::create_directories(replaced, ec);
      const std::string kept = (replaced / (SerialOf(*old) + ".pem")).string();
      WritePrivate(kept, *old, false);
      written.push_back(kept);
    }
    const std::string subject = SubjectForRole(role);
    const Pem identity = IssueCertificate(ca, subject, options.validity);
    WritePrivate(files.private_key, identity.private_key, true);
    WritePrivate(files.identity_certificate, identity.certificate, false);
    WritePrivate(files.permissions,
                 SmimeSign(ca, PermissionsXml(grant, subject, options.validity, options.partition)), false);
    written.insert(written.end(), {files.identity_certificate, files.private_key, files.permissions});
    for (const char* name : {"ca.pem", "governance.p7s", "crl.pem"}) {  // The role folder stands alone.
      const fs::path from = fs::path(options.out_dir) / name, to = fs::path(files.private_key).parent_path() / name;
      if (fs::exists(from)) WritePrivate(to.string(), ReadOrThrow(from.string(), name), false);
    }
  }
  return written;
}

int WriteRevocationList(const std::string& dir, const Validity& validity) {
  const Pem ca{ReadOrThrow((fs::path(dir) / "ca.pem").string(), "CA certificate"),
               ReadOrThrow((fs::path(dir) / "ca.key").string(), "CA key")};
  std::vector<std::string> revoked;
  std::error_code ec;
  for (const auto& role : fs::directory_iterator(dir, ec)) {
    const fs::path replaced = role.path() / "replaced";
    if (!role.is_directory() || !fs::is_directory(replaced)) continue;
    for (const auto& cert : fs::directory_iterator(replaced, ec)) {
      if (cert.path().extension() == ".pem") revoked.push_back(ReadOrThrow(cert.path().string(), "replaced certificate"));
    }
  }
  const std::string crl = MakeRevocationList(ca, revoked, validity);
  WritePrivate((fs::path(dir) / "crl.pem").string(), crl, false);
  for (const auto& role : fs::directory_iterator(dir, ec)) {  // Each role folder's copy.
    if (role.is_directory() && fs::exists(role.path() / "identity.pem")) {
      WritePrivate((role.path() / "crl.pem").string(), crl, false);
    }
  }
  return static_cast<int>(revoked.size());
}

void CheckSecurityFiles(const SecurityFiles& files) {
  const std::string identity_ca = ReadOrThrow(files.identity_ca, "identity CA");
  const std::string permissions_ca = ReadOrThrow(files.permissions_ca, "permissions CA");
  const std::string certificate = ReadOrThrow(files.identity_certificate, "identity certificate");
  const std::string key = ReadOrThrow(files.private_key, "private key");
  const std::string governance = ReadOrThrow(files.governance, "governance document");
  const std::string permissions = ReadOrThrow(files.permissions, "permissions document");
  Require(CertificateProblem(identity_ca, identity_ca, std::chrono::system_clock::now()), files.identity_ca,
          "identity CA");
  Require(CertificateProblem(certificate, identity_ca, std::chrono::system_clock::now()),
          files.identity_certificate, "identity certificate");
  if (!files.revocation_list.empty()) {
    const std::string problem =
        RevocationProblem(certificate, ReadOrThrow(files.revocation_list, "revocation list"), identity_ca);
    if (problem.rfind("revoked", 0) == 0) {
      throw Error("security: identity certificate " + files.identity_certificate + ": " + problem + " by " +
                  files.revocation_list + ": a rotation replaced it; use the role's new identity");
    }
    Require(problem, files.revocation_list, "revocation list");
  }
  Require(KeyProblem(key, certificate), files.private_key, "private key");
  Require(SignatureProblem(governance, permissions_ca), files.governance, "governance document");
  Require(SignatureProblem(permissions, permissions_ca), files.permissions, "permissions document");
}

}  // namespace pse::security
